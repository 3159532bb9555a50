# tests/eval/eval.mk — `make eval`: retrieval quality of the static pose hint
# and the Quick, Draw! yoga drawings through it (issue 4 part 6; figures, not
# assertions; a few minutes).  Included from the Makefile:
#     include tests/eval/eval.mk
# Uses the Makefile's CC, CFLAGS, PKG_CFLAGS, LDLIBS, BUILD, CORE_LIB and
# db.mk's DB_TOOL.  The edge database is built from ../shared/data when it is
# there (never copied into the repository).

SHARED_DATA ?= ../shared/data
EVAL_BIN    := $(BUILD)/eval/eval_static_hint
EVAL_EDGES  := $(BUILD)/eval/edges.tmdb
EVAL_ARGS   ?=

$(EVAL_BIN): tests/eval/eval_static_hint.c tests/eval/hint_support.h $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PKG_CFLAGS) -Itests/eval -o $@ $< $(CORE_LIB) $(LDLIBS)

$(EVAL_EDGES): $(DB_TOOL)
	@mkdir -p $(dir $@)
	@if [ -d $(SHARED_DATA)/images/tracemove-edges ]; then \
	  $(DB_TOOL) build -q -o $@ --edges $(SHARED_DATA)/images/tracemove-edges; \
	else echo "eval: $(SHARED_DATA) is not here; the Quick, Draw! part is skipped"; fi

.PHONY: eval
eval: $(EVAL_BIN) $(EVAL_EDGES)
	$(EVAL_BIN) --edges-db $(EVAL_EDGES) --out $(BUILD)/eval \
	  --quickdraw $(SHARED_DATA)/sketches/quickdraw/yoga_15.ndjson $(EVAL_ARGS)
