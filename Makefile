# spate: top-level build. `make` builds every stage into bin/, `make test` runs the suite,
# `make demo` runs the default study, `make bench` runs the benchmarks.
# Missing Debian packages are installed by tools/deps.sh (as root) or the command is printed.

CC      ?= gcc
PKGS    := hdf5-serial inih gdal assimp cairo
# CFLAGS, LDFLAGS and LDLIBS are the user's (make CFLAGS='-O3 -march=native' keeps working); the
# flags the build needs live apart in SPATE_* and always come after them (expanded when used, so
# that pkg-config sees the packages build/.deps has just installed)
CFLAGS  ?= -O2 -g
SPATE_CFLAGS   = -fno-math-errno -fno-trapping-math -std=c11 -D_DEFAULT_SOURCE -Wall -Wextra \
                 -fopenmp -Icommon $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
SPATE_LDLIBS   = $(shell pkg-config --libs $(PKGS) 2>/dev/null) -lm
SPATE_LDFLAGS  = -fopenmp

COMMON_SRC := $(wildcard common/*.c)
COMMON_OBJ := $(COMMON_SRC:%.c=build/%.o)
STAGES     := $(notdir $(wildcard stages/*))
BINS       := $(STAGES:%=bin/spate-%)
UNIT_SRC   := $(wildcard tests/unit/test_*.c)
UNIT_BINS  := $(UNIT_SRC:tests/unit/%.c=build/tests/%)

.PHONY: all deps test test-field demo bench bench-quick clean
# objects are kept (they are not intermediate files to delete after linking)
.SECONDARY:
all: build/.deps $(BINS)

build/.deps: tools/deps.sh
	@tools/deps.sh
	@mkdir -p build && touch $@

build/%.o: %.c $(wildcard common/*.h stages/*/*.h) | build/.deps
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(SPATE_CFLAGS) -c $< -o $@

# The pair loop may fuse a*b + c into one FMA (-std=c11 turns GCC's default contraction off):
# ~5 % faster there, rounding within float32's own (docs/architecture.md, "Pair loop").
build/stages/solve/interact.o: SPATE_CFLAGS += -ffp-contract=fast

# written whole under another name, then renamed: a link never reads a half-written archive
# (nor one that an interrupted ar left behind), and members of removed sources do not linger
build/libspate.a: $(COMMON_OBJ)
	@rm -f $@.tmp
	ar rcs $@.tmp $^
	@mv -f $@.tmp $@

# one executable per stage: every .c in stages/<name>/ plus the common library
.SECONDEXPANSION:
bin/spate-%: $$(addprefix build/,$$(subst .c,.o,$$(wildcard stages/$$*/*.c))) build/libspate.a
	@mkdir -p bin
	$(CC) $(LDFLAGS) $(SPATE_LDFLAGS) -o $@ $^ $(LDLIBS) $(SPATE_LDLIBS)

build/tests/%: tests/unit/%.c build/libspate.a $(wildcard stages/*/*.c stages/*/*.h) | build/.deps
	@mkdir -p build/tests
	$(CC) $(CFLAGS) $(SPATE_CFLAGS) -o $@ $< build/libspate.a $(LDLIBS) $(SPATE_LDLIBS) -lcmocka
$(UNIT_BINS): tests/unit/test_util.h # the unit tests' shared fixtures

# measurement tool of the physics tests (tests/physics/*.sh); not named test_* so run.sh skips it
build/tests/analyze: tests/physics/analyze.c build/libspate.a | build/.deps
	@mkdir -p build/tests
	$(CC) $(CFLAGS) $(SPATE_CFLAGS) -o $@ $< build/libspate.a $(LDLIBS) $(SPATE_LDLIBS)

test: all $(UNIT_BINS) build/tests/analyze
	@tests/run.sh

# the field tier: the demo and Malpasset studies to their ends, with checks on what they wrote
# (tests/field/run.sh; about 25 minutes on 2 quiet cores, most of it Malpasset)
test-field: all
	@tests/field/run.sh

# the default study: the georeferenced demo valley (every stage, about a minute on 2 cores)
DEMO ?= pipelines/demo
demo: all
	@$(MAKE) --no-print-directory -C $(DEMO)

# the bench's core-to-core latency probe (bench/pingpong.c, the scaling case)
build/bench/pingpong: bench/pingpong.c
	@mkdir -p build/bench
	$(CC) -O2 -Wall -Wextra -std=c11 -pthread -o $@ $<

# the footprint and cell-weight timing of common/vector.c and stages/damage/cells.c
# (bench/vecbench.c, docs/speed.md)
build/bench/vecbench: bench/vecbench.c build/stages/damage/cells.o build/libspate.a | build/.deps
	@mkdir -p build/bench
	$(CC) $(CFLAGS) $(SPATE_CFLAGS) -o $@ $< build/stages/damage/cells.o build/libspate.a \
	    $(LDLIBS) $(SPATE_LDLIBS)

bench: all build/bench/pingpong
	@bench/run.sh full

bench-quick: all build/bench/pingpong
	@bench/run.sh quick

clean:
	rm -rf build bin
