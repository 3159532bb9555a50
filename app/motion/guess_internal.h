/* guess_internal.h — what guess.c (the mask), guess_axis.c (its axis as a
 * tree) and guess_fit.c (the tree read as a figure) share.  Not for other
 * modules.  Cells are indices y · TM_GUESS_GRID + x of the grid. */
#ifndef TM_GUESS_INTERNAL_H
#define TM_GUESS_INTERNAL_H

#include "guess.h"

/* The 8 neighbours of cell c of mask m as bits, north first, clockwise. */
unsigned tm_guess_neighbours(const uint8_t *m, int c);
/* 0→1 transitions round a neighbourhood of tm_guess_neighbours. */
int tm_guess_transitions(unsigned nb);
/* ---- guess_axis.c ---- */
/* Centre of cell c in document units; distance of two points. */
void tm_guess_cell_pos(const tm_guess_t *g, int c, float p[2]);
float tm_guess_dist(const float a[2], const float b[2]);
/* The axis cells (g->mask on) into g->list. */
void tm_guess_collect(tm_guess_t *g);
/* Drops specks and joins every piece of the axis to the largest by a
 * straight line between their nearest cells; recollects. */
void tm_guess_link(tm_guess_t *g);
/* Ends of the axis into g->ends: one neighbour, or two touching ones. */
void tm_guess_find_ends(tm_guess_t *g);
/* The largest distance value within path length lim of cell e (its cell
 * in *at). */
int tm_guess_blob_near(tm_guess_t *g, int e, float lim, int *at);
/* 1 when cell c is the centre of a round blob of the mask. */
int tm_guess_round_blob(tm_guess_t *g, int c);
/* The axis as a tree rooted at r: g->par, hops, dist, BFS order in list,
 * reach / reach2 / reach_child; g->mark 1 on reached cells. */
void tm_guess_build_tree(tm_guess_t *g, int r);
int tm_guess_lca(const tm_guess_t *g, int a, int b);
/* 1 when end e is a short fork (shorter than thr) of a longer branch. */
int tm_guess_is_spur(tm_guess_t *g, int e, float thr);
/* Cells from e up the tree to stop (inclusive) into g->pcell and their
 * positions into g->path, e first; returns the count. */
int tm_guess_path_up(tm_guess_t *g, int e, int stop);

/* ---- guess_fit.c, guess_strokes.c ---- */
/* A limb found on the axis or read from strokes. */
typedef struct {
    int end, junction;          /* cells: limb end, where it leaves        */
    int sharp;                  /* leaves at a junction (no wider body)    */
    int bent;                   /* the bend is a clear corner              */
    int attach;                 /* index of the start on the end→junction path */
    int width;                  /* median distance value along the limb    */
    float start[2], mid[2], tip[2];
    float line[2], out[2];      /* a point and the outward direction near
                                   the start (for sharpening junctions)   */
    float len;                  /* path length, cells                      */
} limb_t;
/* An arm thinning merged with the body, from its strokes, leaving the
 * trunk near x or down it (down: the trunk's unit direction); J the
 * joints so far, found[] the n limbs already found; bend at ratio when no
 * two strokes meet.  1 when found (into *L). */
int tm_guess_arm_from_strokes(tm_guess_t *g, const float x[2], const float down[2], const float (*J)[2],
                              const limb_t *found, int n, float ratio, limb_t *L);
/* Two legs thinning merged, from their strokes setting off down from the
 * pelvis x.  1 when found (into L[0], L[1]). */
int tm_guess_legs_from_strokes(tm_guess_t *g, const float x[2], float ratio, limb_t L[2]);
/* Legs seen from the side labelled against the arms' swing (F's joints);
 * half_width: the legs' half-width over the height. */
void tm_guess_legs_against_arms(const tm_guess_t *g, tm_guess_fit_t *F, float half_width);

/* ---- guess_fit.c ---- */
/* Reads the thinned mask (g->mask, distances g->dt) as a figure into
 * g->fit[k]; adds its cost to g->units. */
void tm_guess_fit(tm_guess_t *g, int k);

#endif
