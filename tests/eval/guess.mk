# guess.mk — the skeleton-guess evaluation (tests/eval/eval_guess.c):
# visitor figures with their true skeletons, the new guess against today's
# (the static hint's pose); figures, not assertions, about a minute.
# Included from the top Makefile; `make eval` runs it, `make eval-guess`
# alone.  GUESS_DB: the database of the hint (default build/default.tmdb).
# The measures and which side counts as a limb's own: README-guess.md.
# Pictures go to build/eval/guess/*.png.

EVAL_GUESS := $(BUILD)/eval/eval_guess
GUESS_DB ?= $(DEFAULT_DB)

$(EVAL_GUESS): tests/eval/eval_guess.c tests/eval/visitor_figures.h tests/support/golden.c $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PKG_CFLAGS) -Itests/support -MMD -MP -o $@ tests/eval/eval_guess.c tests/support/golden.c \
	  $(CORE_LIB) $(LDLIBS)

.PHONY: eval-guess
eval-guess: $(EVAL_GUESS) $(GUESS_DB)
	@mkdir -p $(BUILD)/eval/guess
	$(RUNNER) $(EVAL_GUESS) $(GUESS_DB) $(BUILD)/eval/guess

eval: eval-guess
