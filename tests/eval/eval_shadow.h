/* eval_shadow.h — the shadow-quality parts of eval_static_hint
 * (eval_shadow.c): coverage, clutter and chamfer of the static hint's
 * shadow on held-out photo edges and on drawings.  Each part runs every
 * variant (extra tm_static_hint_params_t flags and a row name) and prints a row
 * per variant; the first variant's pictures go to OUT/shadow/.
 * Depends on shadow/static_hint.h. */
#ifndef TM_EVAL_SHADOW_H
#define TM_EVAL_SHADOW_H

#include "shadow/static_hint.h"

/* Leave one subject out over the PNGs of edges_dir: a query's database is
 * db_dir/SUBJECT.tmdb (all subjects but its own); pictures TAG-NAME.png. */
void eval_shadow_loso(const char *edges_dir, const char *db_dir, const char *tag, const char *outdir,
                      const unsigned *flags, const char *const *names, int n_variants);
/* 1: the drawings' part also prints one line per drawing. */
extern int eval_shadow_each;
/* The Quick, Draw! drawings of ndjson against dbpath; pictures TAG-NN.png. */
void eval_shadow_drawings(const char *ndjson, const char *dbpath, const char *tag, const char *outdir,
                          const unsigned *flags, const char *const *names, int n_variants);

#endif
