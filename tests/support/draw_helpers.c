/* draw_helpers.c — see draw_helpers.h. */
#include "draw_helpers.h"

void image_line(uint8_t *img, float x0, float y0, float x1, float y1, float w)
{
    float dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
    for (int y = 0; y < TM_EDGE_SIZE; y++)
        for (int x = 0; x < TM_EDGE_SIZE; x++) {
            float px = (float)x + 0.5f - x0, py = (float)y + 0.5f - y0;
            float t = len2 > 0 ? (px * dx + py * dy) / len2 : 0.0f;
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            float ex = px - t * dx, ey = py - t * dy;
            if (ex * ex + ey * ey <= 0.25f * w * w) img[y * TM_EDGE_SIZE + x] = 0;
        }
}

void image_step(uint8_t *img, float cx, float cy, float nx, float ny)
{
    for (int y = 0; y < TM_EDGE_SIZE; y++)
        for (int x = 0; x < TM_EDGE_SIZE; x++) {
            float d = ((float)x + 0.5f - cx) * nx + ((float)y + 0.5f - cy) * ny;
            float v = 127.5f + 255.0f * d;
            img[y * TM_EDGE_SIZE + x] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
        }
}
