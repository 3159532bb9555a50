# db-builder/db.mk — builds $(BUILD)/tracemove-db, the offline database tool
# (design §2, §5), and the default database $(BUILD)/default.tmdb that the
# app opens (design §6).  Included from the Makefile.
#
# Uses the Makefile's CC, CFLAGS, PKG_CFLAGS, LDLIBS, BUILD, CORE_LIB and
# check_debs: the descriptor, min-hash and file format come from app/
# (libtmcore), so the index is built by the same code that queries it.
# OpenCV (the --video source) comes from db-builder/video.mk when present.

DB_TOOL    := $(BUILD)/tracemove-db
DB_SRC     := $(filter-out db-builder/video_cv.c,$(wildcard db-builder/*.c))
DB_OBJ     := $(DB_SRC:%.c=$(BUILD)/%.o)

-include db-builder/video.mk

$(DB_OBJ): CFLAGS += $(VIDEO_CFLAGS)

$(DB_TOOL): $(DB_OBJ) $(VIDEO_OBJ) $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -pthread -o $@ $(DB_OBJ) $(VIDEO_OBJ) $(CORE_LIB) $(LDLIBS) $(VIDEO_LIBS)

# the builder without its main(), for tests/unit/test_dbbuild.c
DB_LIB     := $(BUILD)/libtmdb.a
$(DB_LIB): $(filter-out $(BUILD)/db-builder/main.o,$(DB_OBJ)) $(VIDEO_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^
$(BUILD)/tests/test_dbbuild: $(DB_LIB) | $(DB_TOOL)
$(BUILD)/tests/test_dbbuild: CFLAGS += -Idb-builder $(VIDEO_CFLAGS)
$(BUILD)/tests/test_dbbuild: TEST_LIBS += $(DB_LIB) $(CORE_LIB) $(VIDEO_LIBS) -pthread
# the motion library's rules and index reader, tests/unit/test_mocap_index.c
$(BUILD)/tests/test_mocap_index: $(DB_LIB)
$(BUILD)/tests/test_mocap_index: CFLAGS += -Idb-builder
$(BUILD)/tests/test_mocap_index: TEST_LIBS += $(DB_LIB) $(CORE_LIB) $(VIDEO_LIBS) -pthread

.PHONY: db-tool db-default db-shared
db-tool: $(DB_TOOL)
all: $(DB_TOOL)

# ---- the default database: what a fresh Debian machine can install --------
# CMU clips from Debian's assimp-testmodels (measured, design §6): 01_03
# walks at ~0.8 m/s during 0-2.5 s, 13-16.5 s and 28-32 s between its
# climbing parts; 01_01 jumps forward during ~1-7 s and 10-16 s; the whole
# of Boxing_Toes (boxing on the toes) from the lead-in rule's start.  And
# the six MIT-licensed AnimatedDrawings clips kept in assets/mocap/ (their
# index.tsv gives the labels: jumping-jacks, dab, jump, wave-hello, zombie,
# dance).  Each clip is projected at 8 views and mirrored; its figures are
# rendered from every 4th animation frame at the 8 views, mirrored, each
# twice: as a mannequin's outline and as a stick figure (lines along the
# bones, a head circle), the two ways visitors draw.
DEB_DEFAULT_DB := assimp-testmodels
DEFAULT_BVH    := /usr/share/assimp/models/BVH
DEFAULT_MOCAP  := assets/mocap/index.tsv
DEFAULT_DB     := $(BUILD)/default.tmdb
DEFAULT_DB_DEPS := $(BUILD)/.deps-default-db
DEFAULT_DB_ARGS := \
  --bvh $(DEFAULT_BVH)/01_03.bvh:walk:0:2.5 \
  --bvh $(DEFAULT_BVH)/01_03.bvh:walk:13:16.5 \
  --bvh $(DEFAULT_BVH)/01_03.bvh:walk:28:32 \
  --bvh $(DEFAULT_BVH)/01_01.bvh:jump:1:7 \
  --bvh $(DEFAULT_BVH)/01_01.bvh:jump:10:16 \
  --bvh $(DEFAULT_BVH)/Boxing_Toes.bvh:boxing:auto:end \
  --mocap-index $(DEFAULT_MOCAP) \
  --mannequins --mannequin-step 4 --mirror --stick-figures

$(DEFAULT_DB_DEPS): db-builder/db.mk | $(DEPS_STAMP)
	$(call check_debs,$(DEB_DEFAULT_DB))
	@mkdir -p $(dir $@) && touch $@

$(DEFAULT_DB): $(DB_TOOL) $(DEFAULT_DB_DEPS) $(DEFAULT_MOCAP) $(wildcard assets/mocap/*/*.bvh)
	$(DB_TOOL) build -q -o $@ $(DEFAULT_DB_ARGS)
	@$(DB_TOOL) verify $@

db-default: $(DEFAULT_DB)
all: $(DEFAULT_DB)

# ---- the full database from ../shared/data (tests and evaluation only:
# Bandai is CC BY-NC and the authors' files have no licence) ---------------
# Every clip of mocap/index.tsv with its label, each whole from the lead-in
# rule's start (mocap.h), the authors' edge images (the person's edges
# alone, --person-only) and mannequins, outlines and stick figures, of
# distinct poses only (--distinct-poses 14: the evaluation's drawings
# database, tests/eval/README-static.md).
SHARED_DATA ?= ../shared/data
SHARED_DB   := $(BUILD)/shared.tmdb
SHARED_MOCAP := $(SHARED_DATA)/mocap
SHARED_DB_ARGS := --mocap-index $(SHARED_MOCAP)/index.tsv \
  --edges $(SHARED_DATA)/images/tracemove-edges --person-only \
  --mannequins --mannequin-step 3 --mirror --stick-figures --distinct-poses 14
# A fixed selection of the BVH clips, PATH:LABEL[:T0:T1], for the mannequin
# retrieval evaluation (tests/eval/eval.mk holds some of them out).
SHARED_BVH := \
  $(SHARED_MOCAP)/cmu/02_01_walk.bvh:walk \
  $(SHARED_MOCAP)/cmu/01_01_forward_jumps.bvh:jump:1:7 \
  $(SHARED_MOCAP)/cmu/01_01_forward_jumps.bvh:jump:10:16 \
  $(SHARED_MOCAP)/cmu/131_03_start_hop_stop_scaled_m.bvh:hop \
  $(SHARED_MOCAP)/cmu/cmu_run_filtered_dazrig.bvh:run \
  $(SHARED_MOCAP)/cmu-iclone/002_03.bvh:run \
  $(SHARED_MOCAP)/cmu-iclone/002_04.bvh:jump \
  $(SHARED_MOCAP)/bandai/dataset-1_walk_normal_001.bvh:walk \
  $(SHARED_MOCAP)/bandai/dataset-1_walk_normal_002.bvh:walk \
  $(SHARED_MOCAP)/bandai/dataset-1_walk-left_normal_001.bvh:walk \
  $(SHARED_MOCAP)/bandai/dataset-1_walk-right_normal_001.bvh:walk \
  $(SHARED_MOCAP)/bandai/dataset-1_walk-back_normal_001.bvh:walk-back \
  $(SHARED_MOCAP)/bandai/dataset-1_run_normal_001.bvh:run \
  $(SHARED_MOCAP)/bandai/dataset-1_dash_normal_001.bvh:dash \
  $(SHARED_MOCAP)/tracemove/walk.bvh:walk

db-shared: $(DB_TOOL)
	@test -d $(SHARED_DATA) || { echo "db-shared: $(SHARED_DATA) is not here."; exit 1; }
	$(DB_TOOL) build -o $(SHARED_DB) $(SHARED_DB_ARGS)
	$(DB_TOOL) info $(SHARED_DB)

# the build benchmark (tests/bench/bench_dbbuild.c) runs the tool
$(BUILD)/bench/bench_dbbuild: | $(DB_TOOL)
