# visitor.mk — the visitor-figure benchmark of the moving pose hint
# (tests/eval/eval_visitor.c; figures, not assertions, about 20 s):
# `make eval-visitor`.  Included from the top Makefile after db.mk.
# The database: VISITOR_DB if given; else, with ../shared/data here, the
# motions of `make db-shared` — every clip of mocap/index.tsv, mirrored,
# prepared as db-shared prepares them — without db-shared's mannequins and
# edge images (the moving hint uses neither; 75 k mannequin figures take
# long to render), built in about ten seconds; else the default database.
# `make eval-visitor-quick` uses a clips-only database of one clip or two
# of each kind (tests/eval/visitor_clips.txt: walk, run, jump, dance,
# zombie, jumping-jacks, walk-back, bow, kick, dribble).  Strips go to
# build/eval/visitor/*.png.

EVAL_VISITOR := $(BUILD)/eval/eval_visitor
VISITOR_CLIPS_DB := $(BUILD)/eval/visitor.tmdb
VISITOR_LIBRARY_DB := $(BUILD)/eval/library.tmdb
ifeq ($(VISITOR_DB),)
ifneq ($(wildcard $(SHARED_DATA)/mocap/index.tsv),)
VISITOR_DB := $(VISITOR_LIBRARY_DB)
else
VISITOR_DB := $(DEFAULT_DB)
endif
endif

$(EVAL_VISITOR): tests/eval/eval_visitor.c tests/eval/visitor_figures.h tests/support/golden.c $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PKG_CFLAGS) -Itests/support -MMD -MP -o $@ tests/eval/eval_visitor.c tests/support/golden.c \
	  $(CORE_LIB) $(LDLIBS)

$(VISITOR_LIBRARY_DB): $(wildcard $(SHARED_DATA)/mocap/index.tsv) $(DB_TOOL)
	@mkdir -p $(dir $@)
	$(DB_TOOL) build -q -o $@ --mocap-index $(SHARED_MOCAP)/index.tsv --mirror

$(VISITOR_CLIPS_DB): tests/eval/visitor_clips.txt $(DB_TOOL)
	@mkdir -p $(dir $@)
	$(DB_TOOL) build -q -o $@ --clips tests/eval/visitor_clips.txt --mirror

.PHONY: eval-visitor eval-visitor-quick
eval-visitor: $(EVAL_VISITOR) $(VISITOR_DB)
	@mkdir -p $(BUILD)/eval/visitor
	$(RUNNER) $(EVAL_VISITOR) $(VISITOR_DB) $(BUILD)/eval/visitor
eval-visitor-quick: $(EVAL_VISITOR) $(VISITOR_CLIPS_DB)
	@mkdir -p $(BUILD)/eval/visitor
	$(RUNNER) $(EVAL_VISITOR) $(VISITOR_CLIPS_DB) $(BUILD)/eval/visitor
