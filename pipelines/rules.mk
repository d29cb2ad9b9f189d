# pipelines/rules.mk: the rules of a spate study. A study folder holds a case file and a
# Makefile of a few lines:
#     SPATE := ../..                      # the spate checkout
#     include $(SPATE)/pipelines/rules.mk
# A terrain study also names its input files (paths as the Makefile sees them):
#     DEM     := ../../data/demo/valley.tif
#     VECTORS := ../../data/demo/reservoir.geojson ../../data/demo/dam.geojson
#     MESHES  :=                          # structure meshes, if any
#     MANNING := landuse.gpkg             # optional: the [terrain] manning_map file(s)
#     POINTS  := points.geojson           # optional: arrival time and maximum level there (the
#                                         # case must name the same file as [outputs] points)
#     ASSETS  := substations.geojson ...  # optional: the [damage] asset files (spate-damage)
#     MAXFIELDS_FLAGS := --times 60,120   # optional: spate-maxfields options
# Any study may name the hydrographs of its inlets ([inlet:NAME] discharge = FILE), so that a
# changed hydrograph reruns the solver:
#     HYDROGRAPHS := inflow.csv
# `make` runs every stage that is out of date; `make particles` or `make solve` runs up to one
# stage; `make -B solve` reruns the solver; `make clean` removes the products.
#
# Lab study:     case.ini -> particles.h5 + boundary.h5 (spate-particles) -> run/ (spate-solve)
# Terrain study: DEM (+ MANNING) -> terrain.h5 (spate-dem) -> scene.h5 (spate-extrude, + VECTORS)
#                -> boundary.h5 (spate-perimeter, + MESHES) -> particles.h5 (spate-particles)
#                -> run/ (spate-solve) -> maxfields/ (spate-maxfields: GeoTIFFs, NetCDF, PNGs)
#                -> damage/ (spate-damage, when ASSETS is set), points.csv (when POINTS is set)
#                -> study.qgs (spate-qgis: QGIS styles beside the maps, a project over them and
#                   the damage layers)
# run/summary.txt is written last, so an interrupted run is rerun.
#
# A stage depends on the sections of the case file it reads, not on the whole file: make keeps
# one copy of those sections per stage under .spate/ and rewrites it only when they changed, so
# a new t_end reruns only the solver, a new water level only extrude and what follows.
# `make -jN` runs stages (and the spate build) in parallel; `make -n` prints what would run and
# `make -q` answers whether anything would, both without writing a file.
#
# How (the design):
# - The section copies are refreshed while make reads this file, before it looks at any mtime:
#   a $(shell) of pipelines/sections.sh rewrites .spate/<stage>.ini only when its content
#   changed. A stage then depends on its copy as a plain file. Under -n or -q (a dry run)
#   sections.sh only names the stages whose copy would change; those copies are given a
#   forced rule whose recipe (the same sections.sh call) -n prints and -q counts as work, so
#   exactly the stages that would rerun are listed, and nothing is written.
# - The stage binaries come from one sub-make of the spate build for all the binaries the study
#   uses (one grouped rule, forced), so under -j there is one make of spate, not one per binary
#   racing on the same objects and archive. It is a recursive $(MAKE) line, so it shares this
#   make's jobserver; its flags are this make's without -B (`make -B solve` reruns the
#   stages, not the compiler) and without the study's command-line variables. Make reads the
#   binaries' mtimes again after it, so a stage reruns only when its binary really changed.
# - In a dry run the sub-make is not run as a build: `make -q` of spate decides, while the
#   makefile is read, whether the binaries are up to date; if not, -n runs the sub-make with -n
#   (it prints the compiles) and the stages that use the binaries are listed as out of date,
#   and -q exits 1.

SPATE ?= ../..
BIN   := $(SPATE)/bin
CASE  ?= case.ini
RUN   ?= run
SOLVE_FLAGS ?=
DEM     ?=
VECTORS ?=
MESHES  ?=
MANNING ?=
POINTS  ?=
ASSETS  ?=
MAXFIELDS_FLAGS ?=
HYDROGRAPHS ?=
# OpenMP threads that spin while they wait make the solver several times slower on a machine
# busy with other work; passive waiting costs little on an idle one
export OMP_WAIT_POLICY ?= passive

.PHONY: all terrain scene perimeter particles solve maxfields damage points qgis restart clean
ifneq ($(strip $(DEM)),)
all: solve maxfields $(if $(strip $(ASSETS)),damage) $(if $(strip $(POINTS)),points) qgis
else
all: solve
endif

solve: $(RUN)/summary.txt
particles: particles.h5

# the stage binaries the study uses (all but damage and points are used by every terrain study)
ifneq ($(strip $(DEM)),)
SPATE_STAGES := dem extrude perimeter particles solve maxfields qgis \
                $(if $(strip $(ASSETS)),damage) $(if $(strip $(POINTS)),points)
else
SPATE_STAGES := particles solve
endif
SPATE_STAGES += $(if $(filter maxfields maxfields/%,$(MAKECMDGOALS)),maxfields) \
                $(if $(filter damage damage/%,$(MAKECMDGOALS)),damage) \
                $(if $(filter points points.csv,$(MAKECMDGOALS)),points) \
                $(if $(filter qgis study.qgs,$(MAKECMDGOALS)),qgis)
SPATE_STAGES := $(sort $(SPATE_STAGES))
SPATE_BINS   := $(SPATE_STAGES:%=$(BIN)/spate-%)

# a dry run: -n or -q among make's one-letter flags (the first word of MAKEFLAGS, when it has any)
DRY_RUN := $(findstring n,$(firstword -$(MAKEFLAGS)))$(findstring q,$(firstword -$(MAKEFLAGS)))

# the sub-make's flags: this make's (jobserver included) without -B; the study's command-line
# variables stay out too (MAKEOVERRIDES, which MAKEFLAGS refers to, emptied for these targets)
spate_letters   = $(firstword -$(MAKEFLAGS))
SPATE_MAKEFLAGS = $(strip $(subst B,,$(patsubst -%,%,$(spate_letters))) \
                  $(wordlist $(if $(filter-out -,$(spate_letters)),2,1),$(words $(MAKEFLAGS)),$(MAKEFLAGS)))
SPATE_MAKE      = MAKEFLAGS='$(subst ','\'',$(SPATE_MAKEFLAGS))' $(MAKE) --no-print-directory \
                  -C $(SPATE) $(SPATE_STAGES:%=bin/spate-%)
$(SPATE_BINS): MAKEOVERRIDES :=

ifeq ($(DRY_RUN),)
$(SPATE_BINS) &: FORCE
	+@$(SPATE_MAKE)
else ifneq ($(shell MAKEFLAGS= $(MAKE) -q --no-print-directory -C $(SPATE) \
                $(SPATE_STAGES:%=bin/spate-%) >/dev/null 2>&1 || echo stale),)
# spate is out of date: -n prints the sub-make's compiles (spate-dry-run); each binary's line,
# not recursive, marks it as remade for the stages that use it, and is what -q finds to do (not
# a grouped rule: make 4.3 does not pass that mark on to the stages from one)
.PHONY: spate-dry-run
spate-dry-run:
	$(if $(findstring n,$(DRY_RUN)),+@$(SPATE_MAKE))
$(SPATE_BINS): spate-dry-run
	@: the spate build above would remake $@
endif
FORCE:

# .spate/<stage>.ini: the case sections a stage reads (section names as awk regexps), without
# comments and blank lines
SECTIONS_dem       := domain|terrain
SECTIONS_extrude   := domain|terrain|water:.*|region:.*|dam:.*
SECTIONS_perimeter := domain|terrain|perimeter|structure:.*
SECTIONS_particles := domain|fluid|terrain|water:.*|region:.*|dam:.*|perimeter|structure:.*|block:.*|wall:.*
SECTIONS_damage    := domain|terrain|damage
# the solver reads every section but [damage] ("!" inverts the match)
SECTIONS_solve     := !damage
SECTIONS_SH        := sh $(SPATE)/pipelines/sections.sh
CASE_STAGES        := $(filter dem extrude perimeter particles solve damage,$(SPATE_STAGES))

# refreshed now (see the header); nothing to do for `make clean`. Under a dry run: the stages
# whose copy would change
ifneq ($(filter-out clean,$(or $(MAKECMDGOALS),all)),)
SECTIONS_CHANGED := $(shell $(SECTIONS_SH) $(if $(DRY_RUN),-n) $(CASE) .spate \
                        $(foreach s,$(CASE_STAGES),$s='$(SECTIONS_$s)'))
endif
ifneq ($(and $(DRY_RUN),$(strip $(SECTIONS_CHANGED))),)
$(SECTIONS_CHANGED:%=.spate/%.ini): FORCE
endif
# what remakes a copy that is missing after that (or under -B, or in a dry run)
.spate/%.ini: | $(CASE)
	@$(SECTIONS_SH) $(CASE) .spate $*='$(SECTIONS_$*)' >/dev/null

ifneq ($(strip $(DEM)),)
terrain: terrain.h5
scene: scene.h5
perimeter: boundary.h5

terrain.h5: .spate/dem.ini $(DEM) $(MANNING) $(BIN)/spate-dem
	$(BIN)/spate-dem --output $@ $(CASE)

scene.h5: .spate/extrude.ini terrain.h5 $(VECTORS) $(BIN)/spate-extrude
	$(BIN)/spate-extrude --terrain terrain.h5 --output $@ $(CASE)

boundary.h5: .spate/perimeter.ini scene.h5 $(MESHES) $(BIN)/spate-perimeter
	$(BIN)/spate-perimeter --scene scene.h5 --output $@ --report perimeter.txt $(CASE)

particles.h5: .spate/particles.ini scene.h5 boundary.h5 $(BIN)/spate-particles
	$(BIN)/spate-particles --scene scene.h5 --boundary boundary.h5 --particles $@ $(CASE)
else
particles.h5 boundary.h5 &: .spate/particles.ini $(BIN)/spate-particles
	$(BIN)/spate-particles --particles particles.h5 --boundary boundary.h5 $(CASE)
endif

$(RUN)/summary.txt: .spate/solve.ini particles.h5 boundary.h5 $(HYDROGRAPHS) $(BIN)/spate-solve
	$(BIN)/spate-solve $(SOLVE_FLAGS) --particles particles.h5 --boundary boundary.h5 --run $(RUN) $(CASE)
	@echo "spate: results in $(CURDIR)/$(RUN)/ (open $(RUN)/particles.xdmf in ParaView)"

# flood maps (GeoTIFFs for QGIS, NetCDF series, PNGs) from run/grids.h5; max_depth.tif stands for the
# set (spate-maxfields renames every output into place together)
maxfields: maxfields/max_depth.tif
maxfields/max_depth.tif: $(RUN)/summary.txt $(BIN)/spate-maxfields
	$(BIN)/spate-maxfields $(MAXFIELDS_FLAGS) --grids $(RUN)/grids.h5 --outdir maxfields

# damage to substations and buildings (spate-damage); summary.md is written last
damage: damage/summary.md
damage/summary.md: .spate/damage.ini $(RUN)/summary.txt $(ASSETS) $(BIN)/spate-damage
	$(BIN)/spate-damage --grids $(RUN)/grids.h5 --outdir damage $(CASE)

# arrival time and maximum water level at the study's points (spate-points), from the monitor
# series the solver sampled there (POINTS must be the case's [outputs] points)
points: points.csv
points.csv: $(RUN)/summary.txt $(POINTS) $(BIN)/spate-points
	$(BIN)/spate-points --points $(POINTS) --run $(RUN) --output $@

# the QGIS project over the maps and, when the study has assets, the damage layers (spate-qgis:
# a .qml beside each map, study.qgs written last)
qgis: study.qgs
study.qgs: maxfields/max_depth.tif $(if $(strip $(ASSETS)),damage/summary.md) $(BIN)/spate-qgis
	$(BIN)/spate-qgis --maps maxfields $(if $(strip $(ASSETS)),--damage damage/assets.gpkg) --output $@

# the study's report (`make report`, not part of `make`): report/index.md, one Markdown page with
# its PNG plots (tools/report/report.py: the run's facts, the flood maps, a hydrograph per
# section, the monitor points' series, the gauge table, the damage tables; a part the study does
# not have is left out with a line saying so), written as report.tmp/ and renamed into place.
# It is remade when an input below or the report's code changed (run/sections.csv and
# monitors.csv come with run/summary.txt, which the solver writes last). A study may add Markdown
# pages of its own under its gauges: REPORT_INCLUDE := gauges.md. Needs Debian's python3 with
# python3-matplotlib (tools/deps.sh installs them when missing).
REPORT_INCLUDE ?=
REPORT_PYTHON  ?= /usr/bin/python3
REPORT_TOOL    := $(SPATE)/tools/report
REPORT_INPUTS  := $(RUN)/summary.txt $(CASE) $(wildcard $(REPORT_TOOL)/*.py) \
                  $(if $(strip $(DEM)),maxfields/max_depth.tif) \
                  $(if $(strip $(POINTS)),points.csv) $(if $(strip $(ASSETS)),damage/summary.md) \
                  $(REPORT_INCLUDE)
.PHONY: report clean-report
report: report/index.md
report/index.md: $(REPORT_INPUTS)
	@$(SPATE)/tools/deps.sh python3 python3-matplotlib
	$(REPORT_PYTHON) $(REPORT_TOOL)/report.py --case $(CASE) --run $(RUN) \
	    $(if $(strip $(DEM)),--maps maxfields) $(if $(strip $(POINTS)),--points points.csv) \
	    $(if $(strip $(ASSETS)),--damage damage) $(REPORT_INCLUDE:%=--include %) --outdir report
clean: clean-report
clean-report:
	rm -rf report report.tmp report.old.tmp

# resume an interrupted run from its checkpoint
restart: particles.h5 boundary.h5
	$(BIN)/spate-solve $(SOLVE_FLAGS) --restart --particles particles.h5 --boundary boundary.h5 --run $(RUN) $(CASE)

clean:
	rm -rf particles.h5 boundary.h5 terrain.h5 scene.h5 perimeter.txt points.csv maxfields damage \
	       study.qgs $(RUN) .spate
