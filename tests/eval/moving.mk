# moving.mk — the moving pose hint evaluation (issue 5 part 7): figures,
# never assertions.  Included from the top Makefile, which makes `make eval`
# run every program in EVAL_PROGRAMS; `make eval-moving` runs this one.
# Runs from the project root so ../shared/data resolves (design: tests and
# evaluations skip without it unless TRACEMOVE_REQUIRE_SHARED=1).

EVAL_MOVING := $(BUILD)/eval/eval_moving_hint
EVAL_PROGRAMS += $(EVAL_MOVING)

$(EVAL_MOVING): tests/eval/eval_moving_hint.c $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PKG_CFLAGS) -MMD -MP -o $@ $< $(CORE_LIB) $(LDLIBS)

# EVAL_MOVING_ARGS: e.g. --step 2 to sample every 2nd frame.
EVAL_MOVING_ARGS ?=
.PHONY: eval-moving
eval-moving: $(EVAL_MOVING)
	$(RUNNER) $(EVAL_MOVING) $(EVAL_MOVING_ARGS)
