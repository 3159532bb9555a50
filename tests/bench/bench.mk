# tests/bench/bench.mk — the databases the static pose hint's benchmarks run
# on and the `make bench` steps that use them.  Included
# from the Makefile after db-builder/db.mk (uses DB_TOOL, DEFAULT_BVH,
# DEFAULT_DB, DEFAULT_DB_DEPS, SHARED_DATA).
#
# Built once into $(BUILD)/bench/ and rebuilt when the db tool changes:
#   edges.tmdb           the shared edge database (the authors' photos'
#                        edge images from ../shared/data, never copied into
#                        the repository; skipped with a message without it)
#   mannequins-3k.tmdb   ~2,900 mannequin figures \  the same clips (CMU
#   mannequins-30k.tmdb  ~29,000 mannequin figures /  01_03 + 01_01 of
#                        Debian's assimp-testmodels, as bench_dbbuild uses)
# The 3k database is an even tenth of the 30k one: every 5th frame (3 fps
# against 15) at every 2nd view (8 yaws against 16), mirrored in both, so
# the two hold the same kind of figures and the 30k/3k cost ratio measures
# size, not a different mix of views.  Both are queried with the same
# drawing (the 3k database's middle figure, bench_static_hint --query-db).

BENCH_DB_DIR  := $(BUILD)/bench
BENCH_EDGES   := $(BENCH_DB_DIR)/edges.tmdb
BENCH_M3K     := $(BENCH_DB_DIR)/mannequins-3k.tmdb
BENCH_M30K    := $(BENCH_DB_DIR)/mannequins-30k.tmdb
BENCH_MANNEQUIN_ARGS := --bvh $(DEFAULT_BVH)/01_03.bvh:walk --bvh $(DEFAULT_BVH)/01_01.bvh:jump \
  --views 16 --mannequins --mannequin-step 1 --mannequin-thin 0 --mirror
STATIC_BENCH := $(BUILD)/bench/bench_static_hint
# The moving hint's benchmark runs on the clips-only database of the whole
# shared library (tests/eval/visitor.mk builds it; bench_moving_hint and
# arm-insns-station.sh take it from $(BUILD)/eval/library.tmdb); without
# ../shared/data nothing is built and the bench says which clips it used.
MOVING_BENCH_DB := $(if $(wildcard $(SHARED_DATA)/mocap/index.tsv),$(VISITOR_LIBRARY_DB))

$(BENCH_M3K): $(DB_TOOL) $(DEFAULT_DB_DEPS)
	@mkdir -p $(dir $@)
	$(DB_TOOL) build -q -o $@.tmp $(BENCH_MANNEQUIN_ARGS) --fps 3 \
	  --mannequin-views 0,45,90,135,180,225,270,315 && mv $@.tmp $@

$(BENCH_M30K): $(DB_TOOL) $(DEFAULT_DB_DEPS)
	@mkdir -p $(dir $@)
	$(DB_TOOL) build -q -o $@.tmp $(BENCH_MANNEQUIN_ARGS) --fps 15 && mv $@.tmp $@

# without ../shared/data the rule makes nothing (and says so each time)
$(BENCH_EDGES): $(DB_TOOL)
	@mkdir -p $(dir $@)
	@if [ -d $(SHARED_DATA)/images/tracemove-edges ]; then \
	  echo "$(DB_TOOL) build -q -o $@ --edges $(SHARED_DATA)/images/tracemove-edges"; \
	  $(DB_TOOL) build -q -o $@.tmp --edges $(SHARED_DATA)/images/tracemove-edges && mv $@.tmp $@; \
	else echo "bench: $(SHARED_DATA)/images/tracemove-edges is not here; the shared edge database is skipped"; fi

# The static hint's part of `make bench` (the last steps of its recipe, and
# `make bench-static-hint` alone): x86 medians, aarch64 counts (their outputs
# kept in $(BUILD)/bench/static-hint-{x86,arm}.txt), then the summary against
# the targets from both (tests/bench/static-hint-summary.sh).
STATIC_BENCH_DBS := $(DEFAULT_DB) $(BENCH_EDGES) $(BENCH_M3K) $(BENCH_M30K)
STATIC_X86_OUT   := $(BUILD)/bench/static-hint-x86.txt
STATIC_ARM_OUT   := $(BUILD)/bench/static-hint-arm.txt
define static_hint_bench_steps
@e=""; [ -f $(BENCH_EDGES) ] && e=$(BENCH_EDGES); \
echo "== $(STATIC_BENCH)"; \
echo "load average $$(cut -d' ' -f1 /proc/loadavg) on $$(nproc) CPUs before the x86 run" > $(STATIC_X86_OUT); \
$(STATIC_BENCH) $${e:+--db $$e} --db $(DEFAULT_DB) --db $(BENCH_M3K) \
  --query-db $(BENCH_M3K) --db $(BENCH_M30K) >> $(STATIC_X86_OUT) || exit 1; \
cat $(STATIC_X86_OUT); \
(ARM_BUILD=$(BUILD)/arm64-bench sh tests/bench/arm-insns-static-hint.sh $$e $(DEFAULT_DB) $(BENCH_M3K) \
  --query-db $(BENCH_M3K) $(BENCH_M30K) || echo "arm-insns-static-hint: FAILED") | tee $(STATIC_ARM_OUT); \
! grep -q '^arm-insns-static-hint: FAILED' $(STATIC_ARM_OUT) || exit 1; \
sh tests/bench/static-hint-summary.sh $(STATIC_X86_OUT) $(STATIC_ARM_OUT) "$$e" $(BENCH_M3K) $(BENCH_M30K)
endef

.PHONY: bench-static-hint
bench-static-hint: $(STATIC_BENCH) $(STATIC_BENCH_DBS)
	$(static_hint_bench_steps)

# The station's start-up and the board table (`make bench`, and
# `make bench-startup` alone): x86 idle-slice figures (bench_startup), the
# aarch64 start-up to the first frame and the idle checks until the static
# hint is on (tests/bench/arm-insns-startup.sh), the cold first query
# (bench_startup --cold, which drops the files' pages: read back after it),
# then every row of the board's table against its budget
# (tests/bench/board-summary.sh, which also reads the station's per-frame
# counts arm-insns-station.sh left in $(STATION_ARM_OUT)).
STARTUP_BENCH   := $(BUILD)/bench/bench_startup
STARTUP_X86_OUT := $(BUILD)/bench/startup-x86.txt
STARTUP_ARM_OUT := $(BUILD)/bench/startup-arm.txt
COLD_OUT        := $(BUILD)/bench/cold-query.txt
STATION_ARM_OUT := $(BUILD)/bench/station-arm.txt
STARTUP_DBS     := $(DEFAULT_DB) $(BENCH_M3K) $(BENCH_M30K)
define startup_bench_steps
@echo "== $(STARTUP_BENCH)"; \
$(STARTUP_BENCH) $(addprefix --db ,$(STARTUP_DBS)) > $(STARTUP_X86_OUT) || exit 1; cat $(STARTUP_X86_OUT); \
(ARM_BUILD=$(BUILD)/arm64-bench sh tests/bench/arm-insns-startup.sh $(STARTUP_DBS) || \
  echo "arm-insns-startup: FAILED") | tee $(STARTUP_ARM_OUT); \
! grep -q '^arm-insns-startup: FAILED' $(STARTUP_ARM_OUT) || exit 1; \
$(STARTUP_BENCH) --cold --db $(DEFAULT_DB) --db $(BENCH_M30K) > $(COLD_OUT) || exit 1; cat $(COLD_OUT); \
for db in $(STARTUP_DBS); do cat $$db > /dev/null; done
endef
define board_summary_step
@sh tests/bench/board-summary.sh $(STATION_ARM_OUT) $(STARTUP_ARM_OUT) $(COLD_OUT) $(STARTUP_DBS)
endef

.PHONY: bench-startup
bench-startup: $(STARTUP_BENCH) $(STARTUP_DBS)
	$(startup_bench_steps)
	$(board_summary_step)
