# mft.h - build, tests, demo, packaging. Outputs go to build/ (and out/).
#   make           build every example program into build/
#   make test      build and run every tests/test_*.c (C99 strict, C++, clang,
#                  ASan/UBSan, LAPACKE when available), examples/hello.c and
#                  the Python tests when python3 exists; final "N passed, N failed"
#   make demo      build and run examples/ramp.c (pictures in out/)
#   make bench     solver step micro-benchmark (bench/bench_step.c)
#   make python    build/libmft.so for the Python module python/mft.py
#   make install   PREFIX=/usr/local (DESTDIR for staging): the header, the
#                  pkg-config files mft.pc and mft-lapacke.pc, the CMake package
#   make uninstall remove what make install wrote
#   make clean     remove build/ and out/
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

.PHONY: all test demo bench clean reading-table examples python install uninstall
PREFIX  ?= /usr/local
DESTDIR ?=
VERSION := $(shell sed -n 's/^\#define MFT_VERSION_STRING "\(.*\)"/\1/p' mft.h)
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
	./$(BUILD)/bench_step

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

# the reading study of docs/MODEL.md §12 (192 cells, ~1 min on one core)
reading-table: | $(BUILD)
	$(CC) $(CFLAGS) examples/reading_table.c -o $(BUILD)/reading_table -lm
	./$(BUILD)/reading_table docs/reading_table.md

# build every example program into build/
examples: | $(BUILD)
	@for f in examples/*.c; do n=$$(basename $$f .c); echo "cc $$f"; $(CC) $(CFLAGS) $$f -o $(BUILD)/$$n -lm || exit 1; done
