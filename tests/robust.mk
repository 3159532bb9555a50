# tests/robust.mk — "nothing breaks and nothing is lost": the
# sanitizer build of the whole suite, valgrind over the headless session
# tests, libFuzzer runs of every tests/fuzz/fuzz_*.c, and the long soak.
# Included from the Makefile after db-builder/db.mk (it uses BUILD,
# CFLAGS, SUPPORT_OBJ, HEADLESS_OBJ, INPUT_LIB, CORE_LIB, LDLIBS, FUZZERS).
#
#   make san                  every test, built with gcc -fsanitize=address,undefined
#   make valgrind             the headless session e2e tests under memcheck
#   make fuzz FUZZ_SECONDS=N  each fuzz target N seconds under clang libFuzzer
#   make fuzz FUZZ_RUNS=N     each fuzz target for N executions (FUZZ_SECONDS
#                             then only caps the time), as CI runs it
#   make soak                 the full soak (1,000,000+ pen events)
#
# Each goal uses its own build folder (SAN_BUILD, FUZZ_BUILD) so the normal
# objects are never mixed with instrumented ones.  The fuzz runs work on a
# copy of the seed corpus under $(FUZZ_BUILD)/corpus: what libFuzzer finds
# stays there; only crash regressions and a few hand-picked seeds go into
# tests/fuzz/corpus (crashes are left as $(FUZZ_BUILD)/crash-<name>-*).

SAN_BUILD    ?= build/san
FUZZ_BUILD   ?= build/fuzz
FUZZ_SECONDS ?= 60
FUZZ_RUNS    ?=
FUZZ_CC      ?= clang
SOAK_EVENTS  ?= 1000000

# -fno-sanitize-recover: an UB report fails the test instead of scrolling by
SAN_FLAGS  := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
# leaks are reported by LeakSanitizer at exit of every test program;
# abort_on_error keeps cmocka from swallowing the report as a plain failure
SAN_ENV    := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0 \
              UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

# The sub-makes read this file through the Makefile's include.
ROBUST_MAKE      = $(MAKE) --no-print-directory

.PHONY: san valgrind fuzz fuzz-build soak

# ---- sanitizers ---------------------------------------------------------------
# -O1 keeps the instrumented suite fast enough for CI and the reports exact.
# The default database is the same bytes whoever builds it (test_dbbuild
# checks determinism), so a plain build's copy is reused rather than made
# again by the instrumented tool (minutes under ASan); -o keeps make from
# remaking it.  Without a plain one the instrumented tool builds it.
SAN_DB_REUSE = $(if $(wildcard $(BUILD)/default.tmdb),-o $(SAN_BUILD)/default.tmdb)
san:
	@if [ -f $(BUILD)/default.tmdb ]; then mkdir -p $(SAN_BUILD) && cp $(BUILD)/default.tmdb $(SAN_BUILD)/default.tmdb; fi
	$(SAN_ENV) $(ROBUST_MAKE) BUILD=$(SAN_BUILD) OPT="-O1 -g" $(SAN_DB_REUSE) \
	  EXTRA_CFLAGS="$(SAN_FLAGS)" EXTRA_LDLIBS="$(SAN_FLAGS)" test

# ---- valgrind -------------------------------------------------------------------
VALGRIND_TESTS := test_replay_session test_export test_moving_hint_session test_static_hint_session
VALGRIND       := valgrind --tool=memcheck --error-exitcode=1 --leak-check=full \
                  --errors-for-leak-kinds=definite --track-fds=no --child-silent-after-fork=yes \
                  --suppressions=tests/valgrind.supp --quiet
valgrind: $(addprefix $(BUILD)/tests/,$(VALGRIND_TESTS)) $(DEFAULT_DB)
	@command -v valgrind >/dev/null || { echo "make valgrind: install valgrind (apt-get install -y valgrind)"; exit 1; }
	@for t in $(VALGRIND_TESTS); do echo "== valgrind $$t"; \
	  BUILD=$(BUILD) $(VALGRIND) $(BUILD)/tests/$$t || exit 1; done; echo "valgrind: all clean"

# ---- libFuzzer ---------------------------------------------------------------------
# The libraries are built by clang with -fsanitize=fuzzer-no-link (coverage
# without libFuzzer's main); each target then links libFuzzer instead of
# tests/fuzz/replay_main.c.
LIBFUZZERS := $(patsubst tests/fuzz/%.c,$(BUILD)/libfuzzer/%,$(wildcard tests/fuzz/fuzz_*.c))

$(BUILD)/libfuzzer/%: tests/fuzz/%.c $(SUPPORT_OBJ) $(HEADLESS_OBJ) $(INPUT_LIB) $(CORE_LIB) | deps-test
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PKG_CFLAGS) -fsanitize=fuzzer -Itests/support -o $@ $< $(SUPPORT_OBJ) $(HEADLESS_OBJ) $(INPUT_LIB) $(CORE_LIB) $(TEST_LIBS)

fuzz-libfuzzers: $(LIBFUZZERS)

fuzz-build:
	@command -v $(FUZZ_CC) >/dev/null || { echo "make fuzz: install clang (apt-get install -y clang libclang-rt-14-dev)"; exit 1; }
	$(ROBUST_MAKE) BUILD=$(FUZZ_BUILD) CC=$(FUZZ_CC) OPT="-O1 -g" \
	  EXTRA_CFLAGS="-fsanitize=fuzzer-no-link $(SAN_FLAGS)" EXTRA_LDLIBS="$(SAN_FLAGS)" fuzz-libfuzzers

# Every target for FUZZ_SECONDS (or FUZZ_RUNS executions, within
# FUZZ_SECONDS) over a fresh copy of its seeds; the first crash stops the
# run and names its input.
fuzz: fuzz-build
	@set -e; for src in tests/fuzz/fuzz_*.c; do \
	  name=$$(basename $$src .c); seeds=tests/fuzz/corpus/$${name#fuzz_}; \
	  work=$(FUZZ_BUILD)/corpus/$${name#fuzz_}; mkdir -p $$work; \
	  if [ -d $$seeds ]; then cp -r $$seeds/. $$work/; fi; \
	  echo "== $$name $(if $(FUZZ_RUNS),$(FUZZ_RUNS) runs within )$(FUZZ_SECONDS) s"; \
	  if ! $(SAN_ENV) $(FUZZ_BUILD)/libfuzzer/$$name $(if $(FUZZ_RUNS),-runs=$(FUZZ_RUNS)) \
	       -max_total_time=$(FUZZ_SECONDS) -timeout=10 \
	       -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix=$(FUZZ_BUILD)/crash-$${name#fuzz_}- \
	       $$work > $(FUZZ_BUILD)/$$name.log 2>&1; then \
	    tail -60 $(FUZZ_BUILD)/$$name.log; \
	    echo "make fuzz: $$name crashed; the input is $(FUZZ_BUILD)/crash-$${name#fuzz_}-*"; exit 1; fi; \
	  grep -E '^stat::number_of_executed_units|^#[0-9]+.*DONE' $(FUZZ_BUILD)/$$name.log | tail -2; \
	done; echo "fuzz: no crash"

# ---- soak ----------------------------------------------------------------------------
# make test runs test_soak short (TM_SOAK_EVENTS unset: 100,000 events);
# this runs the full one.
soak: $(BUILD)/tests/test_soak $(DEFAULT_DB)
	BUILD=$(BUILD) TM_SOAK_EVENTS=$(SOAK_EVENTS) $(BUILD)/tests/test_soak
