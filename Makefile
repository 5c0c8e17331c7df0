# mft.h - build, tests, demo and benchmark. Outputs go to build/.
#   make         build every example program into build/
#   make test    build and run every tests/test_*.c (C99 strict, C++, clang,
#                ASan/UBSan, LAPACKE when available); final "N passed, N failed"
#   make demo    build and run examples/ramp.c
#   make bench   solver cost against N per back end (bench/bench_step.c; CSV + SVG in build/)
#   make clean   remove build/
ifeq ($(origin CC),default)
CC := gcc
endif
ifeq ($(origin CXX),default)
CXX := g++
endif
BUILD   := build
WARN    := -Wall -Wextra -Wpedantic -Werror
CFLAGS  := -std=c99 -O2 $(WARN) -I.
LAPACKE := $(wildcard /usr/include/lapacke.h)

.PHONY: all test demo bench clean reading-table examples
all: examples

test:
	@CC="$(CC)" CXX="$(CXX)" BUILD="$(BUILD)" bash tests/run_all.sh

$(BUILD):
	@mkdir -p $(BUILD)

demo: | $(BUILD)
	$(CC) $(CFLAGS) examples/ramp.c -o $(BUILD)/ramp -lm
	./$(BUILD)/ramp

ifneq ($(LAPACKE),)
BENCH_FLAGS := -DMFT_USE_LAPACKE
BENCH_LIBS  := -llapacke
endif

bench: | $(BUILD)
	$(CC) $(CFLAGS) $(BENCH_FLAGS) bench/bench_step.c -o $(BUILD)/bench_step $(BENCH_LIBS) -lm
	./$(BUILD)/bench_step 5 $(BUILD)/bench_step.csv $(BUILD)/bench_step.svg

clean:
	rm -rf $(BUILD)

# the reading study of docs/MODEL.md §12 (192 cells, ~1 min on one core)
reading-table: | $(BUILD)
	$(CC) $(CFLAGS) examples/reading_table.c -o $(BUILD)/reading_table -lm
	./$(BUILD)/reading_table docs/reading_table.md

# build every example program into build/
examples: | $(BUILD)
	@for f in examples/*.c; do n=$$(basename $$f .c); echo "cc $$f"; $(CC) $(CFLAGS) $$f -o $(BUILD)/$$n -lm || exit 1; done
