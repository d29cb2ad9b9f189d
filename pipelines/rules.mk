# pipelines/rules.mk: the rules of a spate study. A study folder holds a case file and a
# Makefile of three lines:
#     SPATE := ../..                      # the spate checkout
#     include $(SPATE)/pipelines/rules.mk
# `make` runs every stage that is out of date; `make particles` or `make solve` runs up to one
# stage; `make -B solve` reruns the solver; `make clean` removes the products.
# Products: particles.h5 + boundary.h5 (spate-particles), run/ (spate-solve; run/summary.txt is
# written last, so an interrupted run is rerun).

SPATE ?= ../..
BIN   := $(SPATE)/bin
CASE  ?= case.ini
RUN   ?= run
SOLVE_FLAGS ?=
# OpenMP threads that spin while they wait make the solver several times slower on a machine
# busy with other work; passive waiting costs little on an idle one
export OMP_WAIT_POLICY ?= passive

.PHONY: all particles solve restart clean
all: solve

particles: particles.h5
solve: $(RUN)/summary.txt

# the stages themselves are products of the spate build (without this make's flags: `make -B`
# in a study reruns the study's stages, it does not rebuild spate)
$(BIN)/spate-%: FORCE
	@MAKEFLAGS= $(MAKE) --no-print-directory -C $(SPATE) bin/spate-$*
FORCE:

particles.h5 boundary.h5 &: $(CASE) $(BIN)/spate-particles
	$(BIN)/spate-particles --particles particles.h5 --boundary boundary.h5 $(CASE)

$(RUN)/summary.txt: particles.h5 boundary.h5 $(CASE) $(BIN)/spate-solve
	$(BIN)/spate-solve $(SOLVE_FLAGS) --particles particles.h5 --boundary boundary.h5 --run $(RUN) $(CASE)
	@echo "spate: results in $(CURDIR)/$(RUN)/ (open $(RUN)/particles.xdmf in ParaView)"

# resume an interrupted run from its checkpoint
restart: particles.h5 boundary.h5
	$(BIN)/spate-solve $(SOLVE_FLAGS) --restart --particles particles.h5 --boundary boundary.h5 --run $(RUN) $(CASE)

clean:
	rm -rf particles.h5 boundary.h5 $(RUN)
