# TraceMove — one entry point: build, run, test, bench.
#
#   make            the app (build/tracemove), its tools and the default database
#   make run        build and open the app (installs missing Debian packages as root)
#   make test       build and run every test (unit, system, golden-image, emulated input)
#   make bench      print the speed figures (medians; aarch64 counts where available)
#   make eval       print the hint evaluations (figures, not assertions)
#   make clean
#
# Variables: PLATFORM (sdl | headless), CROSS_COMPILE (e.g. aarch64-linux-gnu-),
# BUILD (output folder), CONFIG_FLAGS (-DTM_...=... overrides of app/tm_config.h),
# GOLDEN_UPDATE=1 (make test regenerates the golden images instead of comparing).
#
# The file reads top to bottom: settings, packages, flags, sources, then the
# included makefiles (db-builder/, tests/), then the rules.  Every variable is
# defined before the line that uses it.

PLATFORM      ?= sdl
CROSS_COMPILE ?=
BUILD         ?= build
CC            := $(CROSS_COMPILE)gcc
CXX           := $(CROSS_COMPILE)g++
AR            := $(CROSS_COMPILE)ar
PKG_CONFIG    ?= pkg-config
OPT           ?= -O2 -g
CONFIG_FLAGS  ?=
SHARED_DATA   ?= ../shared/data

# ---- Debian packages by name: what building, running and testing need -------
DEB_BUILD := gcc make pkg-config libsdl2-dev libevdev-dev libevemu-dev \
             libfreetype-dev fonts-dejavu-core libpng-dev zlib1g-dev libgif-dev
DEB_TEST  := libcmocka-dev libexpat1-dev
DEB_RUN   := xauth xvfb
# the db-builder's video and photo edges, and the clips of the default database
DEB_OPENCV     := libopencv-dev
DEB_DEFAULT_DB := assimp-testmodels

# The board: Debian's cross compiler and multiarch :arm64 -dev packages;
# the tests run under qemu-aarch64 (binfmt is not mounted: called explicitly).
ARM_TRIPLET := aarch64-linux-gnu
DEB_ARM   := gcc-$(ARM_TRIPLET) qemu-user libsdl2-dev:arm64 libevdev-dev:arm64 libevemu-dev:arm64 \
             libfreetype-dev:arm64 libpng-dev:arm64 zlib1g-dev:arm64 libgif-dev:arm64 libcmocka-dev:arm64 libexpat1-dev:arm64
ifeq ($(CROSS_COMPILE),)
  DEB_ALL   := $(DEB_BUILD) $(DEB_TEST) $(DEB_OPENCV) $(DEB_DEFAULT_DB)
  RUNNER    ?=
else
  PKG_CONFIG := PKG_CONFIG_LIBDIR=/usr/lib/$(patsubst %-,%,$(CROSS_COMPILE))/pkgconfig:/usr/share/pkgconfig pkg-config
  RUNNER    ?= qemu-aarch64 -L /
  DEB_ALL   := $(DEB_ARM)
endif

# ---- flags -------------------------------------------------------------------
# app/ is platform-blind: it is compiled with the flags of the libraries it
# uses (FreeType for text, libpng, zlib and giflib for export) and nothing
# else, so an SDL, libevdev, evemu or OpenCV header there does not compile;
# $(PLATFORM_BLIND) below also refuses a direct include of one by name.
# platform/, db-builder/ and tests/ see the display and input libraries too.
CORE_PKGS     := freetype2 libpng zlib
PLATFORM_PKGS := sdl2 libevdev evemu
CORE_PKG_CFLAGS = $(shell $(PKG_CONFIG) --cflags $(CORE_PKGS) 2>/dev/null)
PKG_CFLAGS      = $(shell $(PKG_CONFIG) --cflags $(CORE_PKGS) $(PLATFORM_PKGS) 2>/dev/null)
PKG_LIBS        = $(shell $(PKG_CONFIG) --libs $(CORE_PKGS) $(PLATFORM_PKGS) 2>/dev/null)

CFLAGS  := -std=c11 $(OPT) -Wall -Wextra -Wshadow -Wno-unused-parameter \
           -D_GNU_SOURCE -Iapp -Iplatform $(CONFIG_FLAGS) $(EXTRA_CFLAGS)
LDLIBS   = $(PKG_LIBS) -lgif -lm $(EXTRA_LDLIBS)
TEST_LIBS = $(LDLIBS) $(shell $(PKG_CONFIG) --libs cmocka expat 2>/dev/null)

# ---- sources -----------------------------------------------------------------
# app/<pipeline>/*.c is the core (libtmcore.a): doc/ draw/ shadow/ motion/ ui/
# run on the kiosk, io/ is what only the db-builder and the CLI use.
CORE_SRC   := $(wildcard app/*/*.c)
CORE_HDR   := $(wildcard app/*.h app/*/*.h)
CORE_OBJ   := $(CORE_SRC:%.c=$(BUILD)/%.o)
INPUT_SRC  := $(wildcard platform/evdev/*.c platform/replay/*.c platform/cpu/*.c)
INPUT_OBJ  := $(INPUT_SRC:%.c=$(BUILD)/%.o)
DISP_SRC   := $(wildcard platform/$(PLATFORM)/*.c)
DISP_OBJ   := $(DISP_SRC:%.c=$(BUILD)/%.o)
HEADLESS_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(wildcard platform/headless/*.c))
MAIN_OBJ   := $(BUILD)/platform/main.o $(BUILD)/platform/cli.o
# Support code that stands in for evdev devices links only into the
# emulated-input tests and the benches (it overrides ioctl and read).
E2E_SUPPORT := tests/support/fake_evdev.c tests/support/e2e_rig.c
SUPPORT_SRC := $(filter-out $(E2E_SUPPORT),$(wildcard tests/support/*.c))
SUPPORT_OBJ := $(SUPPORT_SRC:%.c=$(BUILD)/%.o)
FAKE_OBJ   := $(E2E_SUPPORT:%.c=$(BUILD)/%.o)
FUZZ_MAIN_OBJ := $(BUILD)/tests/fuzz/replay_main.o

CORE_LIB   := $(BUILD)/libtmcore.a
INPUT_LIB  := $(BUILD)/libtminput.a
APP        := $(BUILD)/tracemove
# what every test, bench and fuzz program links besides its own source
TEST_OBJ   := $(SUPPORT_OBJ) $(HEADLESS_OBJ) $(INPUT_LIB) $(CORE_LIB)

UNIT_TESTS   := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(wildcard tests/unit/test_*.c))
SYSTEM_TESTS := $(patsubst tests/system/%.c,$(BUILD)/tests/%,$(wildcard tests/system/test_*.c))
E2E_TESTS    := $(patsubst tests/e2e/%.c,$(BUILD)/tests/%,$(wildcard tests/e2e/test_*.c))
BENCHES      := $(patsubst tests/bench/%.c,$(BUILD)/bench/%,$(wildcard tests/bench/bench_*.c))
FUZZERS      := $(patsubst tests/fuzz/%.c,$(BUILD)/fuzz/%,$(wildcard tests/fuzz/fuzz_*.c))

# ---- dependencies: check, install as root, or print the exact line ------------
# The package check is an included makefile: when it installs something,
# make starts again and sees the new packages (pkg-config answers change).
DEPS_STAMP := $(BUILD)/.deps.mk

define check_debs
	@missing=""; for p in $(1); do \
	  dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "Installing missing Debian packages:$$missing"; \
	    (apt-get install -y -q $$missing || (apt-get update -q && apt-get install -y -q $$missing)) >/dev/null || exit 1; \
	  else \
	    echo "Missing Debian packages. Run:"; echo "  sudo apt-get install -y$$missing"; exit 1; \
	  fi; \
	fi
endef

# ---- one recipe for every program: its own source, the objects and
# libraries among its prerequisites, then the libraries it needs --------------
#   $(call link_prog,EXTRA_FLAGS,LIBS)
define link_prog
@mkdir -p $(dir $@)
$(CC) $(CFLAGS) $(PKG_CFLAGS) $(1) -MMD -MP -o $@ $(filter %.c %.o %.a,$^) $(2)
endef

.PHONY: all run test bench eval clean deps deps-test install board test-arm
all: $(APP)

# ---- the included parts: db-builder, evaluations, benches, robustness ------
# (each names what it uses from this file at its top; all of it is above)
include db-builder/db.mk
include tests/eval/eval.mk
include tests/eval/moving.mk
include tests/eval/visitor.mk
include tests/eval/guess.mk
include tests/bench/bench.mk
include tests/robust.mk

# the database the end-to-end hint tests open: the native one in a cross build
ifeq ($(CROSS_COMPILE),)
TEST_DB := $(DEFAULT_DB)
else
NATIVE_BUILD ?= build
TEST_DB := $(NATIVE_BUILD)/default.tmdb
endif

$(DEPS_STAMP): Makefile $(wildcard db-builder/*.mk)
	@if [ -n "$(CROSS_COMPILE)" ] && ! dpkg --print-foreign-architectures | grep -qx arm64; then \
	  if [ "$$(id -u)" = 0 ]; then dpkg --add-architecture arm64 && apt-get update -q >/dev/null; \
	  else echo "Run: sudo dpkg --add-architecture arm64 && sudo apt-get update"; exit 1; fi; fi
	$(call check_debs,$(DEB_ALL))
	@mkdir -p $(BUILD) && echo "# packages checked: $(DEB_ALL)" > $@

ifeq ($(filter clean,$(MAKECMDGOALS)),)
-include $(DEPS_STAMP)
endif

deps: $(DEPS_STAMP)
deps-test: $(DEPS_STAMP)

# ---- objects -----------------------------------------------------------------
# Built objects are never intermediate: a second `make test` relinks nothing.
.SECONDARY:

$(BUILD)/app/%.o: app/%.c | $(DEPS_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(CORE_PKG_CFLAGS) -MMD -MP -c $< -o $@

$(BUILD)/%.o: %.c | $(DEPS_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PKG_CFLAGS) -MMD -MP -c $< -o $@

# A direct include of a platform library's header anywhere under app/ stops
# the build with the file and line (the flags above catch indirect ones).
PLATFORM_BLIND := $(BUILD)/.platform-blind
PLATFORM_HEADERS := SDL|SDL2/|libevdev|evemu|linux/input|opencv|cv\.h
$(PLATFORM_BLIND): $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(dir $@)
	@if grep -nE '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]($(PLATFORM_HEADERS))' $^; then \
	  echo "app/ is platform-blind: the include above belongs in platform/ (SDL, libevdev, evemu) or db-builder/ (OpenCV)."; \
	  exit 1; fi
	@touch $@

$(CORE_LIB): $(CORE_OBJ) | $(PLATFORM_BLIND)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

$(INPUT_LIB): $(INPUT_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

$(APP): $(MAIN_OBJ) $(DISP_OBJ) $(INPUT_LIB) $(CORE_LIB)
	$(call link_prog,,$(LDLIBS))

# ---- run -----------------------------------------------------------------------
# The app and what it opens: the default database (hints on from the first
# run) and the db tool that builds it.  Without a display the X virtual
# framebuffer is installed like the other packages and the exact line that
# runs the station on it is printed.
RUN_ARGS ?=
run: $(APP) $(DB_TOOL) $(DEFAULT_DB)
	@if [ -z "$$DISPLAY$$WAYLAND_DISPLAY" ] && [ ! -e /dev/dri/card0 ] && [ -z "$$SDL_VIDEODRIVER" ]; then \
	  echo "make run: no display here (no DISPLAY, WAYLAND_DISPLAY or /dev/dri)."; \
	  if ! command -v xvfb-run >/dev/null; then \
	    if [ "$$(id -u)" = 0 ]; then echo "Installing missing Debian packages: $(DEB_RUN)"; \
	      (apt-get install -y -q $(DEB_RUN) || (apt-get update -q && apt-get install -y -q $(DEB_RUN))) >/dev/null || exit 1; \
	    else echo "  Missing Debian package xvfb (a virtual screen). Run:"; echo "  sudo apt-get install -y $(DEB_RUN)"; fi; \
	  fi; \
	  echo "  On a desktop run it from a graphical session; on a server run it on a virtual screen:"; \
	  echo "  xvfb-run -a -s '-screen 0 1280x800x24' make run"; \
	  exit 1; fi
	$(APP) --db $(DEFAULT_DB) $(RUN_ARGS)

# ---- tests ---------------------------------------------------------------------
# unit: one module each; system: the build, the board install, saving under
# kill; e2e: sessions through the emulated pen (with the fake evdev devices).
$(BUILD)/tests/%: tests/unit/%.c $(TEST_OBJ) | deps-test
	$(call link_prog,-Itests/support,$(TEST_LIBS))
$(BUILD)/tests/%: tests/system/%.c $(TEST_OBJ) | deps-test
	$(call link_prog,-Itests/support,$(TEST_LIBS))
$(BUILD)/tests/%: tests/e2e/%.c $(FAKE_OBJ) $(TEST_OBJ) | deps-test
	$(call link_prog,-Itests/support,$(TEST_LIBS))

# Each test program runs from the repository root; tests/run-tests prints
# every program's cmocka report and a closing "N passed, N failed" line.
# Fuzz targets also run, as plain replays over their seed corpus
# (tests/fuzz/corpus/<name>/), one test case each.  The OpenCV probe the
# video test runs and the default database the hint tests open are built
# first.
FUZZ_CASES = $(foreach f,$(FUZZERS),fuzz:$(f):tests/fuzz/corpus/$(patsubst fuzz_%,%,$(notdir $(f))))

test: $(UNIT_TESTS) $(SYSTEM_TESTS) $(E2E_TESTS) $(FUZZERS) $(CV_PROBE) $(TEST_DB) $(APP)
	@BUILD=$(BUILD) RUNNER="$(RUNNER)" TRACEMOVE_DB=$(TEST_DB) sh tests/run-tests \
	  $(UNIT_TESTS) $(SYSTEM_TESTS) $(E2E_TESTS) $(FUZZ_CASES)

# ---- fuzz targets built as plain replay programs over tests/fuzz/corpus ------------
$(BUILD)/fuzz/%: tests/fuzz/%.c $(FUZZ_MAIN_OBJ) $(TEST_OBJ) | deps-test
	$(call link_prog,-Itests/support,$(TEST_LIBS))

# ---- the board (aarch64) ----------------------------------------------------------
ARM_MAKE = $(MAKE) --no-print-directory CROSS_COMPILE=$(ARM_TRIPLET)- BUILD=$(BUILD)/arm64
board:
	$(ARM_MAKE) $(BUILD)/arm64/tracemove
# the tests under qemu use the database the (native) db-builder makes
# (under emulation the soak is shortened: the full one is `make soak`)
test-arm: $(DEFAULT_DB)
	TM_SOAK_EVENTS=$${TM_SOAK_EVENTS:-32000} $(ARM_MAKE) NATIVE_BUILD=$(BUILD) test

# ---- benchmarks ------------------------------------------------------------------
$(BUILD)/bench/%: tests/bench/%.c $(FAKE_OBJ) $(TEST_OBJ)
	$(call link_prog,-Itests/support,$(TEST_LIBS))

# Figures, never assertions: x86 medians from every bench program, then the
# aarch64 instruction counts of the board (when the cross compiler and
# ../shared/tools/arm-insns are there); the static hint's part comes last,
# on its own databases, with its summary against the targets
# (tests/bench/bench.mk; `make bench-static-hint` runs that part alone),
# and last the board's table, every row against its budget
# (`make bench-startup` runs the start-up part and the table alone).
eval: eval-moving

bench: $(BENCHES) $(DEFAULT_DB) $(DB_TOOL) $(STATIC_BENCH_DBS) $(MOVING_BENCH_DB)
	@echo "machine: $$(uname -m), $$(nproc) cores, $$(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -1)"
	@for b in $(filter-out $(STATIC_BENCH) $(STARTUP_BENCH),$(BENCHES)); do echo "== $$b"; BUILD=$(BUILD) $$b || exit 1; done
	@ARM_BUILD=$(BUILD)/arm64-bench sh tests/bench/arm-insns-station.sh > $(STATION_ARM_OUT) || exit 1; cat $(STATION_ARM_OUT)
	$(startup_bench_steps)
	$(static_hint_bench_steps)
	$(board_summary_step)

clean:
	rm -rf $(BUILD)

# ---- install (the board's service, udev rule, settings) ------------------------
install: all
	DESTDIR="$(DESTDIR)" BIN="$(APP)" DB="$(BUILD)/default.tmdb" sh board/install.sh

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
