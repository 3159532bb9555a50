# visitor.mk — the visitor-figure benchmark of the moving pose hint
# (tests/eval/eval_visitor.c; figures, not assertions, about a minute):
# `make eval-visitor`.  Included from the top Makefile after db.mk.
# The database: VISITOR_DB if given; else build/shared.tmdb when
# `make db-shared` has built it; else, with ../shared/data here, a
# clips-only database of one clip or two of each kind of motion
# (tests/eval/visitor_clips.txt: walk, run, jump, dance, zombie,
# jumping-jacks, walk-back, bow, kick, dribble), built in a second; else
# the default database.  Strips go to build/eval/visitor/*.png.

EVAL_VISITOR := $(BUILD)/eval/eval_visitor
VISITOR_CLIPS_DB := $(BUILD)/eval/visitor.tmdb
ifeq ($(VISITOR_DB),)
ifneq ($(wildcard $(SHARED_DB)),)
VISITOR_DB := $(SHARED_DB)
else ifneq ($(wildcard $(SHARED_DATA)/mocap/index.tsv),)
VISITOR_DB := $(VISITOR_CLIPS_DB)
else
VISITOR_DB := $(DEFAULT_DB)
endif
endif

$(EVAL_VISITOR): tests/eval/eval_visitor.c tests/eval/visitor_figures.h tests/support/golden.c $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PKG_CFLAGS) -Itests/support -MMD -MP -o $@ tests/eval/eval_visitor.c tests/support/golden.c \
	  $(CORE_LIB) $(LDLIBS)

$(VISITOR_CLIPS_DB): tests/eval/visitor_clips.txt $(DB_TOOL)
	@mkdir -p $(dir $@)
	$(DB_TOOL) build -q -o $@ --clips tests/eval/visitor_clips.txt --mirror

.PHONY: eval-visitor
eval-visitor: $(EVAL_VISITOR) $(VISITOR_DB)
	@mkdir -p $(BUILD)/eval/visitor
	$(RUNNER) $(EVAL_VISITOR) $(VISITOR_DB) $(BUILD)/eval/visitor
