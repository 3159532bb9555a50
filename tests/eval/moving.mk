# moving.mk — the moving pose hint evaluation: figures, never assertions.
# Included from the top Makefile; `make eval` runs it after the static
# hint's part, `make eval-moving` alone.  It reads the clips the way the
# database builder does (db-builder/mocap.c is linked in), from the project
# root so ../shared/data resolves (it skips without the data unless
# TRACEMOVE_REQUIRE_SHARED=1).

EVAL_MOVING := $(BUILD)/eval/eval_moving_hint

$(EVAL_MOVING): tests/eval/eval_moving_hint.c $(BUILD)/db-builder/mocap.o $(CORE_LIB)
	$(call link_prog,-Idb-builder,$(LDLIBS))

# EVAL_MOVING_ARGS: e.g. --step 2 to sample every 2nd frame.
EVAL_MOVING_ARGS ?=
.PHONY: eval-moving
eval-moving: $(EVAL_MOVING)
	$(RUNNER) $(EVAL_MOVING) $(EVAL_MOVING_ARGS)
