/* guess_internal.h — what guess.c (the mask) and guess_fit.c (the reading
 * of its axis as a figure) share.  Not for other modules. */
#ifndef TM_GUESS_INTERNAL_H
#define TM_GUESS_INTERNAL_H

#include "guess.h"

/* The 8 neighbours of cell c of mask m as bits, north first, clockwise. */
unsigned tm_guess_neighbours(const uint8_t *m, int c);
/* 0→1 transitions round a neighbourhood of tm_guess_neighbours. */
int tm_guess_transitions(unsigned nb);
/* Reads the thinned mask (g->mask, distances g->dt) as a figure into
 * g->fit[k]; adds its cost to g->units. */
void tm_guess_fit(tm_guess_t *g, int k);

#endif
