# tests/eval/eval.mk — `make eval`: retrieval quality of the static pose hint,
# the Quick, Draw! yoga drawings through it, and the shadow's fit (coverage,
# clutter, chamfer) on held-out photos and drawings (figures, not
# assertions; a few minutes).  Included from the Makefile after db.mk:
#     include tests/eval/eval.mk
# Uses the Makefile's CC, CFLAGS, PKG_CFLAGS, LDLIBS, BUILD, CORE_LIB and
# db.mk's DB_TOOL and DEFAULT_DB_DEPS.  The databases are built from
# ../shared/data when it is there (never copied into the repository); what
# the table means is in tests/eval/README-static.md.

SHARED_DATA ?= ../shared/data
EVAL_BIN    := $(BUILD)/eval/eval_static_hint
EVAL_EDGES  := $(BUILD)/eval/edges.tmdb
EVAL_ARGS   ?=

# ---- mannequin retrieval: whole clips held out ------------------------------
# Two databases of mannequin figures (db-builder --mannequins) with their
# exact 2D poses: EVAL_MQ_DB from the kept clips (8 views, mirrored, as the
# default database is built) and EVAL_MQ_QUERIES from the held-out clips
# only (8 views, not mirrored: the mirrors would repeat the same poses),
# whose figures are the queries.
# With the shared data: CMU 02_01 (a walk; the Bandai walks and the authors'
# walk.bvh stay in) and the Daz-rig CMU run (CMU 02_03 and the Bandai run and
# dash stay in) are held out; every other BVH clip of the shared database
# (db.mk's SHARED_DB_ARGS) is kept.  Without it: Debian's 01_03 walk at
# 13-16.5 s is held out, the other two walks and the jumps of the default
# database are kept (one subject only: an easier test).  The Daz run and
# 01_03 start at 0.05 s: their first BVH frame is the rig's T-pose.
# EVAL_MQ_STEP=K queries every K-th held-out figure (1: all).
EVAL_MQ_STEP ?= 1
EVAL_MQ_OPTS := --mannequins --mannequin-step 2
ifneq ($(wildcard $(SHARED_DATA)/mocap/cmu/02_01_walk.bvh),)
EVAL_MQ_SRC  := shared
EVAL_MQ_M    := $(SHARED_DATA)/mocap
EVAL_MQ_DEPS :=
EVAL_MQ_NOTE := mannequin retrieval on $(EVAL_MQ_M) clips
# db.mk's shared clips (SHARED_BVH) without the two held out
EVAL_MQ_OUT  := $(SHARED_MOCAP)/cmu/02_01_walk.bvh:walk $(SHARED_MOCAP)/cmu/cmu_run_filtered_dazrig.bvh:run
EVAL_MQ_KEEP := $(foreach c,$(filter-out $(EVAL_MQ_OUT),$(SHARED_BVH)),--bvh $(c))
EVAL_MQ_HELD := \
  --bvh $(SHARED_MOCAP)/cmu/02_01_walk.bvh:walk \
  --bvh $(SHARED_MOCAP)/cmu/cmu_run_filtered_dazrig.bvh:run:0.05:end
else
EVAL_MQ_SRC  := debian
EVAL_MQ_M    := $(DEFAULT_BVH)
EVAL_MQ_DEPS := $(DEFAULT_DB_DEPS)
EVAL_MQ_NOTE := $(SHARED_DATA)/mocap is not here: mannequin retrieval falls back to Debian's $(DEFAULT_BVH) clips (one subject)
EVAL_MQ_KEEP := \
  --bvh $(EVAL_MQ_M)/01_03.bvh:walk:0.05:2.5 \
  --bvh $(EVAL_MQ_M)/01_03.bvh:walk:28:32 \
  --bvh $(EVAL_MQ_M)/01_01.bvh:jump:1:7 \
  --bvh $(EVAL_MQ_M)/01_01.bvh:jump:10:16
EVAL_MQ_HELD := \
  --bvh $(EVAL_MQ_M)/01_03.bvh:walk:13:16.5
endif
EVAL_MQ_DB      := $(BUILD)/eval/mq-$(EVAL_MQ_SRC).tmdb
EVAL_MQ_QUERIES := $(BUILD)/eval/mq-$(EVAL_MQ_SRC)-held-out.tmdb
# The same two with every pose also drawn as a stick figure (db-builder
# --stick-figures): the pose errors of stick-figure queries beside the
# outline queries of the same poses.
EVAL_MQ_SDB      := $(BUILD)/eval/mq-$(EVAL_MQ_SRC)-sticks.tmdb
EVAL_MQ_SQUERIES := $(BUILD)/eval/mq-$(EVAL_MQ_SRC)-sticks-held-out.tmdb

EVAL_SRC := tests/eval/eval_static_hint.c tests/eval/eval_shadow.c
$(EVAL_BIN): $(EVAL_SRC) tests/eval/hint_support.h tests/eval/eval_shadow.h tests/eval/shadow_metrics.h $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PKG_CFLAGS) -Itests/eval -o $@ $(EVAL_SRC) $(CORE_LIB) $(LDLIBS)

# ---- the shadow on held-out photos: leave one subject out -------------------
# One database per subject of the shared edge images (the file name's prefix
# before the first '-'), holding every other subject's images: a folder of
# links to them is what --edges reads.
EVAL_PHOTOS   := $(SHARED_DATA)/images/tracemove-edges
EVAL_LOSO     := $(BUILD)/eval/loso
EVAL_LOSO_OK  := $(EVAL_LOSO)/.built
$(EVAL_LOSO_OK): $(DB_TOOL) tests/eval/eval.mk
	@mkdir -p $(EVAL_LOSO)
	@if [ -d $(EVAL_PHOTOS) ]; then \
	  for s in $$(ls $(EVAL_PHOTOS) | grep '\.png$$' | cut -d- -f1 | sort -u); do \
	    rm -rf $(EVAL_LOSO)/others-$$s && mkdir -p $(EVAL_LOSO)/others-$$s; \
	    for f in $(abspath $(EVAL_PHOTOS))/*.png; do \
	      case $$(basename $$f) in $$s-*) ;; *) ln -s $$f $(EVAL_LOSO)/others-$$s/;; esac; \
	    done; \
	    $(DB_TOOL) build -q -o $(EVAL_LOSO)/$$s.tmdb --edges $(EVAL_LOSO)/others-$$s || exit 1; \
	  done; \
	else echo "eval: $(EVAL_PHOTOS) is not here; the held-out photo part is skipped"; fi
	@touch $@

# The same with the person's edges alone (db-builder --person-only: the
# room found in the other frames of each sequence and dropped), and the
# person-only images themselves as queries (what a visitor tracing the
# photo draws), from one person-only build of every image, dumped back.
EVAL_LOSO_P    := $(BUILD)/eval/loso-person
EVAL_LOSO_P_OK := $(EVAL_LOSO_P)/.built
EVAL_PHOTOS_P  := $(BUILD)/eval/person-edges
$(EVAL_LOSO_P_OK): $(DB_TOOL) tests/eval/eval.mk $(EVAL_LOSO_OK)
	@mkdir -p $(EVAL_LOSO_P) $(EVAL_PHOTOS_P)
	@if [ -d $(EVAL_PHOTOS) ]; then \
	  for d in $(EVAL_LOSO)/others-*; do s=$${d##*/others-}; \
	    $(DB_TOOL) build -q -o $(EVAL_LOSO_P)/$$s.tmdb --edges $$d --person-only || exit 1; \
	  done; \
	  $(DB_TOOL) build -q -o $(EVAL_LOSO_P)/all.tmdb --edges $(EVAL_PHOTOS) --person-only || exit 1; \
	  n=$$(ls $(EVAL_PHOTOS) | grep -c '\.png$$'); i=0; while [ $$i -lt $$n ]; do \
	    src=$$($(DB_TOOL) dump $(EVAL_LOSO_P)/all.tmdb $$i $(EVAL_PHOTOS_P)/tmp.png | sed 's/.*(\([^,]*\),.*/\1/'); \
	    mv $(EVAL_PHOTOS_P)/tmp.png $(EVAL_PHOTOS_P)/$${src##*/} || exit 1; i=$$((i+1)); \
	  done; rm -f $(EVAL_LOSO_P)/all.tmdb; \
	fi
	@touch $@

# ---- drawings against the mannequins (outlines and stick figures) of the
# whole motion library -------------------------------------------------------
# Every clip of ../shared/data/mocap/index.tsv (walks, runs, bows, waves,
# kicks, punches, dances, …), distinct poses only (db-builder
# --distinct-poses: a pose within EVAL_DISTINCT px, mean joint distance, of
# one already kept for its view is skipped), so the ten matches of a query
# are ten different figures.  Without the shared data: Debian's clips.
EVAL_DISTINCT ?= 14
ifeq ($(EVAL_MQ_SRC),shared)
EVAL_MQ_ALL_SRC := --mocap-index $(SHARED_MOCAP)/index.tsv
else
EVAL_MQ_ALL_SRC := $(EVAL_MQ_KEEP) $(EVAL_MQ_HELD)
endif
EVAL_MQ_ALL := $(BUILD)/eval/mq-$(EVAL_MQ_SRC)-all.tmdb
$(EVAL_MQ_ALL): $(DB_TOOL) tests/eval/eval.mk $(EVAL_MQ_DEPS)
	@mkdir -p $(dir $@)
	$(DB_TOOL) build -q -o $@ $(EVAL_MQ_ALL_SRC) $(EVAL_MQ_OPTS) --mirror --stick-figures \
	  --distinct-poses $(EVAL_DISTINCT)

$(EVAL_EDGES): $(DB_TOOL)
	@mkdir -p $(dir $@)
	@if [ -d $(SHARED_DATA)/images/tracemove-edges ]; then \
	  $(DB_TOOL) build -q -o $@ --edges $(SHARED_DATA)/images/tracemove-edges; \
	else echo "eval: $(SHARED_DATA) is not here; the Quick, Draw! part is skipped"; fi

$(EVAL_MQ_DB): $(DB_TOOL) tests/eval/eval.mk $(EVAL_MQ_DEPS)
	@mkdir -p $(dir $@)
	$(DB_TOOL) build -q -o $@ $(EVAL_MQ_KEEP) $(EVAL_MQ_OPTS) --mirror

$(EVAL_MQ_QUERIES): $(DB_TOOL) tests/eval/eval.mk $(EVAL_MQ_DEPS)
	@mkdir -p $(dir $@)
	$(DB_TOOL) build -q -o $@ $(EVAL_MQ_HELD) $(EVAL_MQ_OPTS)

$(EVAL_MQ_SDB): $(DB_TOOL) tests/eval/eval.mk $(EVAL_MQ_DEPS)
	@mkdir -p $(dir $@)
	$(DB_TOOL) build -q -o $@ $(EVAL_MQ_KEEP) $(EVAL_MQ_OPTS) --mirror --stick-figures

$(EVAL_MQ_SQUERIES): $(DB_TOOL) tests/eval/eval.mk $(EVAL_MQ_DEPS)
	@mkdir -p $(dir $@)
	$(DB_TOOL) build -q -o $@ $(EVAL_MQ_HELD) $(EVAL_MQ_OPTS) --stick-figures

.PHONY: eval
eval: $(EVAL_BIN) $(EVAL_EDGES) $(EVAL_MQ_DB) $(EVAL_MQ_QUERIES) $(EVAL_MQ_SDB) $(EVAL_MQ_SQUERIES) \
      $(EVAL_LOSO_OK) $(EVAL_LOSO_P_OK) $(EVAL_MQ_ALL)
	@echo "eval: $(EVAL_MQ_NOTE)"
	@if [ "$(EVAL_MQ_SRC)" = debian ] && [ "$$TRACEMOVE_REQUIRE_SHARED" = 1 ]; then \
	  echo "eval: TRACEMOVE_REQUIRE_SHARED=1 and $(SHARED_DATA)/mocap is missing: failing"; exit 1; fi
	$(EVAL_BIN) --edges-db $(EVAL_EDGES) --out $(BUILD)/eval \
	  --mq-db $(EVAL_MQ_DB) --mq-queries $(EVAL_MQ_QUERIES) --mq-step $(EVAL_MQ_STEP) \
	  --mq-stick-db $(EVAL_MQ_SDB) --mq-stick-queries $(EVAL_MQ_SQUERIES) \
	  --quickdraw $(SHARED_DATA)/sketches/quickdraw/yoga_15.ndjson \
	  --loso-edges $(EVAL_PHOTOS) --loso-dbs $(EVAL_LOSO) --qd-db $(EVAL_MQ_ALL) \
	  --loso-person-edges $(EVAL_PHOTOS_P) --loso-person-dbs $(EVAL_LOSO_P) $(EVAL_ARGS)

# The shadow's fit alone (part 4 of README-static.md: held-out photos and
# the Quick, Draw! drawings against the whole library), pictures in
# $(BUILD)/eval/shadow/: a minute or two once the databases are built.
.PHONY: eval-shadow
eval-shadow: $(EVAL_BIN) $(EVAL_EDGES) $(EVAL_LOSO_OK) $(EVAL_LOSO_P_OK) $(EVAL_MQ_ALL)
	$(EVAL_BIN) --only shadow --edges-db $(EVAL_EDGES) --out $(BUILD)/eval \
	  --quickdraw $(SHARED_DATA)/sketches/quickdraw/yoga_15.ndjson \
	  --loso-edges $(EVAL_PHOTOS) --loso-dbs $(EVAL_LOSO) --qd-db $(EVAL_MQ_ALL) \
	  --loso-person-edges $(EVAL_PHOTOS_P) --loso-person-dbs $(EVAL_LOSO_P) $(EVAL_ARGS)
