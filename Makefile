# mft.h - build, tests, demo, packaging. Outputs go to build/ (and out/).
#   make           build every example program into build/ (the implementation
#                  compiled once and linked into each; make -j in parallel)
#   make test      tests/run_all.sh: every tests/test_*.c built and run as
#                  C99 (strict) and C++ (when g++ exists; the calibration
#                  tests on a subset checked against C99), ASan/UBSan and TSan
#                  runs, fuzz, fault injection, clang and LAPACKE builds when
#                  installed, examples/hello.c, every example built as a user
#                  does, the Python tests when python3 exists; one line per
#                  test, the CPU per stage, and "N passed, N failed". A build
#                  whose command, compiler and inputs are unchanged is
#                  skipped ("build cached"; MFT_TEST_REBUILD=1 builds all).
#                  BUILD=dir (environment or make variable) moves build/
#   make demo      build and run examples/ramp.c (pictures in out/)
#   make bench     solver cost against N per back end (bench/bench_step.c; CSV + SVG in build/)
#   make python    build/libmft.so for the Python module python/mft.py
#   make install   PREFIX=/usr/local (DESTDIR for staging): the header, the
#                  pkg-config files mft.pc and mft-lapacke.pc, the CMake package
#   make uninstall remove what make install wrote
#   make docs      regenerate every committed figure, CSV and table under docs/
#                  from the code as it is (the only target that writes into
#                  docs/; examples write to out/ otherwise), and docs/numbers.txt,
#                  whose numbers tests/test_docs.c checks against README.md, docs/
#   make shard-check  reading table as 3 shards + merge against one run (byte-identical)
#   make clean     remove build/ and out/
ifeq ($(origin CC),default)
CC := gcc
endif
ifeq ($(origin CXX),default)
CXX := g++
endif
BUILD   ?= build
WARN    := -Wall -Wextra -Wpedantic -Werror
CFLAGS  := -std=c99 -O2 $(WARN) -I.
# make OPENMP=1: sweeps and maps run their independent cells on every core
# (the same results with any thread count; OMP_NUM_THREADS sets the count)
ifeq ($(OPENMP),1)
CFLAGS  += -fopenmp
endif
LAPACKE := $(wildcard /usr/include/lapacke.h)

.PHONY: FORCE all test demo bench clean reading-table shard-check examples python install uninstall docs docs-calibration lab
PREFIX  ?= /usr/local
DESTDIR ?=
VERSION := $(shell sed -n 's/^\#define MFT_VERSION_STRING "\(.*\)"/\1/p' mft.h)
all: examples

test:
	@CC="$(CC)" CXX="$(CXX)" BUILD="$(BUILD)" bash tests/run_all.sh

$(BUILD):
	@mkdir -p $(BUILD)

demo: $(BUILD)/ramp
	$(BUILD)/ramp

ifneq ($(LAPACKE),)
BENCH_FLAGS := -DMFT_USE_LAPACKE
BENCH_LIBS  := -llapacke
endif

bench: | $(BUILD)
	$(CC) $(CFLAGS) $(BENCH_FLAGS) bench/bench_step.c -o $(BUILD)/bench_step $(BENCH_LIBS) -lm
	./$(BUILD)/bench_step 5 $(BUILD)/bench_step.csv $(BUILD)/bench_step.svg

clean:
	rm -rf $(BUILD) out

# the shared library the Python module loads (only the mftpy_* shim is exported)
python: | $(BUILD)
	$(CC) $(CFLAGS) -fPIC -shared -fvisibility=hidden python/mft_py.c -o $(BUILD)/libmft.so -lm

install:
	install -d $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PREFIX)/share/pkgconfig $(DESTDIR)$(PREFIX)/share/cmake/mft
	install -m 644 mft.h $(DESTDIR)$(PREFIX)/include/mft.h
	for f in mft mft-lapacke; do \
	  sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(VERSION)|' packaging/$$f.pc.in > $(DESTDIR)$(PREFIX)/share/pkgconfig/$$f.pc; done
	install -m 644 packaging/mftConfig.cmake $(DESTDIR)$(PREFIX)/share/cmake/mft/mftConfig.cmake
	sed -e 's|@VERSION@|$(VERSION)|' packaging/mftConfigVersion.cmake.in > $(DESTDIR)$(PREFIX)/share/cmake/mft/mftConfigVersion.cmake
	@echo "installed mft.h $(VERSION) into $(DESTDIR)$(PREFIX)"

uninstall:
	rm -f $(DESTDIR)$(PREFIX)/include/mft.h $(DESTDIR)$(PREFIX)/share/pkgconfig/mft.pc \
	      $(DESTDIR)$(PREFIX)/share/pkgconfig/mft-lapacke.pc
	rm -rf $(DESTDIR)$(PREFIX)/share/cmake/mft

# the reading table split into K shards and merged, against one run (byte for byte)
shard-check:
	@CC="$(CC)" BUILD="$(BUILD)" bash tests/shard_check.sh

# the reading study of docs/MODEL.md §12 (192 cells + the wider scan, a few
# minutes on one core); writes out/ (make docs writes docs/)
reading-table: $(BUILD)/reading_table
	@mkdir -p out
	./$(BUILD)/reading_table out/reading_table.md out/reading_counts.md

# every committed figure/CSV/table under docs/, from the code as it is.
# SVG -> PNG with rsvg-convert when it is installed (else the PNGs are left).
SVG2PNG := $(shell command -v rsvg-convert 2>/dev/null)
png = $(if $(SVG2PNG),rsvg-convert -b white $(1) -o $(2),@echo "skipped (no rsvg-convert): $(2)")
docs: examples
	@mkdir -p $(BUILD)/docs docs/figures docs/img
	./$(BUILD)/before_after > docs/numbers.txt
	./$(BUILD)/draw_module docs/figures
	$(call png,docs/figures/module.svg,docs/figures/module.png)
	$(call png,docs/figures/connectors.svg,docs/figures/connectors.png)
	$(call png,docs/figures/reconstruction.svg,docs/figures/reconstruction.png)
	./$(BUILD)/ramp --out $(BUILD)/docs > $(BUILD)/docs/ramp.log
	cp $(BUILD)/docs/ramp_planar.svg $(BUILD)/docs/ramp_cylinder.svg $(BUILD)/docs/ramp_curve.svg docs/figures/
	$(call png,docs/figures/ramp_planar.svg,docs/figures/ramp_planar.png)
	$(call png,docs/figures/ramp_cylinder.svg,docs/figures/ramp_cylinder.png)
	$(call png,docs/figures/ramp_curve.svg,docs/figures/ramp_curve.png)
	./$(BUILD)/path $(BUILD)/docs > $(BUILD)/docs/path.log
	cp $(BUILD)/docs/path.svg docs/figures/path.svg
	$(call png,docs/figures/path.svg,docs/figures/path.png)
	./$(BUILD)/design_map 8 8 docs/design_map > $(BUILD)/docs/design_map.log
	$(call png,docs/design_map.svg,docs/design_map.png)
	./$(BUILD)/s11_sweep docs/img > $(BUILD)/docs/s11_sweep.log
	./$(BUILD)/s11_transitions docs/img > $(BUILD)/docs/s11_transitions.log
	./$(BUILD)/s9_map docs/img --compare --quiet > $(BUILD)/docs/s9_map.log
	$(call png,docs/img/s9_map.svg,docs/figures/s9_map.png)
	./$(BUILD)/calibrate --quiet --svg docs/calibration_demo.svg > docs/calibration_demo.txt
	$(call png,docs/calibration_demo.svg,docs/calibration_demo.png)
	$(MAKE) --no-print-directory BUILD=$(BUILD) docs-calibration
	./$(BUILD)/reading_table docs/reading_table.md docs/reading_counts.md > $(BUILD)/docs/reading_table.log
	@echo "docs/ regenerated; run make test (tests/test_docs.c checks docs/numbers.txt against the code and README.md)"

# README's calibration walk-through: the data files under examples/data/
# (gen_data), calibrate on each with its picture in docs/figures/ and the
# figures README quotes appended to docs/numbers.txt (examples/cal_docs.h;
# tests/test_docs.c recomputes them from these files), the truth of each
# file, the MFT demo, and the detection rates of calib_sweep
# (docs/calib_sweep.md, carried verbatim by README). Part of make docs.
CAL_TRUTH = awk -F': ' -v tag=$(2) '{v[$$1] = $$2} END {e = v["effect"]; printf "%s_truth = %s %s, noise SD %s\n", tag, e, \
  (e in v) ? v[e] : v["amplitude"], v["noise_sd"]}' $(1) >> docs/numbers.txt
# make lab [LAB_N=20] [LAB_SEED=1]: draw LAB_N lab-like data sets with the
# independent generator tests/lab/labgen.py (Python 3, stdlib only), run
# calibrate on each as README tells a user to and print the summary table
# (out/lab/summary.md; every file under out/lab), with the residual of the
# library's model under the true laws (tests/lab/truth_rms.c). Not part of make test.
LAB_N    ?= 20
LAB_SEED ?= 1
lab: $(BUILD)/calibrate | $(BUILD)
	$(CC) $(CFLAGS) tests/lab/truth_rms.c -o $(BUILD)/lab_truth_rms -lm
	python3 tests/lab/run_lab.py --n $(LAB_N) --first-seed $(LAB_SEED) --calibrate $(BUILD)/calibrate \
	  --truth-rms $(BUILD)/lab_truth_rms --out out/lab

docs-calibration: $(BUILD)/gen_data $(BUILD)/calibrate $(BUILD)/calib_sweep
	@mkdir -p $(BUILD)/docs docs/figures examples/data
	@touch docs/numbers.txt; grep -v '^cal_' docs/numbers.txt > $(BUILD)/docs/numbers.tmp || true
	@mv $(BUILD)/docs/numbers.tmp docs/numbers.txt
	./$(BUILD)/gen_data --seed 3 --control force --effect friction --specimens 4 --trials 2 \
	  --out examples/data/cft_force.csv --truth examples/data/cft_force_truth.txt
	./$(BUILD)/gen_data --seed 3 --control displacement --effect compliance --specimens 4 --trials 2 \
	  --out examples/data/cft_displacement.csv --truth examples/data/cft_displacement_truth.txt
	./$(BUILD)/gen_data --seed 11 --effect sensor_offset --specimens 3 --trials 2 --export examples/data/machine \
	  --sep semicolon --decimal-comma --compression-positive --truth examples/data/machine_truth.txt
	./$(BUILD)/calibrate examples/data/cft_force.csv --quiet --svg docs/figures/cal_force.svg \
	  --numbers docs/numbers.txt --tag cal_force > $(BUILD)/docs/cal_force.log
	./$(BUILD)/calibrate examples/data/cft_displacement.csv --quiet --svg docs/figures/cal_disp.svg \
	  --numbers docs/numbers.txt --tag cal_disp > $(BUILD)/docs/cal_disp.log
	./$(BUILD)/calibrate examples/data/machine_1.txt examples/data/machine_2.txt examples/data/machine_3.txt \
	  --columns t=Time,u=Extension,F=Load --sign compression-positive --quiet --svg docs/figures/cal_export.svg \
	  --numbers docs/numbers.txt --tag cal_export > $(BUILD)/docs/cal_export.log
	$(call CAL_TRUTH,examples/data/cft_force_truth.txt,cal_force)
	$(call CAL_TRUTH,examples/data/cft_displacement_truth.txt,cal_disp)
	$(call CAL_TRUTH,examples/data/machine_truth.txt,cal_export)
	./$(BUILD)/calibrate --demo-mft --quiet --svg docs/figures/cal_mft.svg --numbers docs/numbers.txt --tag cal_mft \
	  > docs/calibration_mft_demo.txt
	$(call CAL_TRUTH,out/mft_demo_truth.txt,cal_mft)
	./$(BUILD)/calib_sweep 3 1 --quiet --md docs/calib_sweep.md > $(BUILD)/docs/calib_sweep.log
	$(call png,docs/figures/cal_force.svg,docs/figures/cal_force.png)
	$(call png,docs/figures/cal_disp.svg,docs/figures/cal_disp.png)
	$(call png,docs/figures/cal_export.svg,docs/figures/cal_export.png)
	$(call png,docs/figures/cal_mft.svg,docs/figures/cal_mft.png)

# build every example program into build/ (make -j builds them in parallel).
# The implementation is compiled once, into $(BUILD)/mft_impl.o, and linked
# into every example: -DMFT_NO_IMPLEMENTATION (mft.h, USAGE) skips the copy
# each example would compile after its own #define MFT_IMPLEMENTATION. Each example still builds alone as
# README shows (cc -std=c99 -O2 -I. examples/X.c -lm): make test checks that.
EXAMPLE_BIN := $(patsubst examples/%.c,$(BUILD)/%,$(wildcard examples/*.c))
examples: $(EXAMPLE_BIN)

# $(BUILD)/flags.txt holds the compiler and flags of the last build and is
# rewritten only when they change (make OPENMP=1, CC=clang, an upgraded
# compiler): everything built from them depends on it, so a change rebuilds
BUILD_ID := $(CC) $(CFLAGS) | $(shell $(CC) --version 2>&1 | head -n 1)
$(BUILD)/flags.txt: FORCE | $(BUILD)
	@printf '%s\n' '$(BUILD_ID)' | cmp -s - $@ || printf '%s\n' '$(BUILD_ID)' > $@
FORCE:

$(BUILD)/mft_impl.o: mft.h $(BUILD)/flags.txt | $(BUILD)
	$(CC) $(CFLAGS) -DMFT_IMPLEMENTATION -x c -c mft.h -o $@

$(EXAMPLE_BIN): $(BUILD)/%: examples/%.c $(BUILD)/mft_impl.o $(BUILD)/flags.txt | $(BUILD)
	$(CC) $(CFLAGS) -DMFT_NO_IMPLEMENTATION -MMD -MP -MT $@ -MF $@.d $< $(BUILD)/mft_impl.o -o $@ -lm

-include $(EXAMPLE_BIN:=.d)
