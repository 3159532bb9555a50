/* tm_config.h — every capacity and every feature default of TraceMove, in one
 * place (style.md §5, §15).
 *
 * The app allocates all of its memory once, at start-up, from the sizes
 * below; nothing grows after that.  A pool that fills is a condition the
 * person sees ("this drawing is full"), never a crash.  Change a size here
 * and every pool, buffer and test follows.
 *
 * Override any value with -DNAME=value (the Makefile passes CONFIG_FLAGS). */
#ifndef TM_CONFIG_H
#define TM_CONFIG_H

/* ---- document ---------------------------------------------------------- */
/* The document lives in a resolution-independent square space of
 * TM_DOC_SIZE × TM_DOC_SIZE units (the paper's canvas was 600×600 pixels;
 * the static-hint query scales it to 300×300). */
#ifndef TM_DOC_SIZE
#define TM_DOC_SIZE 600.0f
#endif
/* How far outside the page a finished stroke may reach: every sample and
 * control point the document keeps lies in [-margin, TM_DOC_SIZE + margin]
 * (points beyond are clamped onto that border when the stroke is made), so
 * deformation and travel, however many frames they run, keep coordinates
 * bounded and the session file always loads (its reader accepts up to
 * 16 × TM_DOC_SIZE). */
#ifndef TM_DOC_COORD_MARGIN
#define TM_DOC_COORD_MARGIN TM_DOC_SIZE
#endif
/* The widest ink a stroke may have, doc units (the session reader's limit). */
#ifndef TM_DOC_MAX_WIDTH
#define TM_DOC_MAX_WIDTH 1000.0f
#endif

#ifndef TM_MAX_FRAMES
#define TM_MAX_FRAMES 240            /* frames in one animation             */
#endif
#ifndef TM_MAX_STROKES
#define TM_MAX_STROKES 8192          /* live strokes (all frames + undo)    */
#endif
#ifndef TM_MAX_FRAME_STROKES
#define TM_MAX_FRAME_STROKES 1024    /* strokes in one frame                */
#endif
#ifndef TM_MAX_SAMPLES
#define TM_MAX_SAMPLES (1u << 20)    /* raw pen samples, all strokes        */
#endif
#ifndef TM_MAX_STROKE_SAMPLES
#define TM_MAX_STROKE_SAMPLES 4096   /* samples in one stroke (longer: split)*/
#endif
#ifndef TM_MAX_CURVE_POINTS
#define TM_MAX_CURVE_POINTS (1u << 19) /* Bézier control points, all strokes */
#endif
#ifndef TM_UNDO_DEPTH
#define TM_UNDO_DEPTH 64             /* undo steps kept (oldest dropped)    */
#endif

/* ---- ink --------------------------------------------------------------- */
#ifndef TM_INK_WIDTH
#define TM_INK_WIDTH 4.0f            /* stroke width at full pressure, doc units */
#endif
#ifndef TM_INK_MIN_WIDTH
#define TM_INK_MIN_WIDTH 0.8f        /* width at the lightest touch         */
#endif
#ifndef TM_ERASER_RADIUS
#define TM_ERASER_RADIUS 10.0f       /* eraser radius, doc units            */
#endif
#ifndef TM_SAMPLE_MIN_DIST
#define TM_SAMPLE_MIN_DIST 0.35f     /* closer pen samples are merged       */
#endif
#ifndef TM_BEZIER_TOLERANCE
#define TM_BEZIER_TOLERANCE 0.75f    /* max distance sample→curve, doc units */
#endif

/* ---- animation --------------------------------------------------------- */
#ifndef TM_DEFAULT_FPS
#define TM_DEFAULT_FPS 12
#endif
#ifndef TM_ONION_DEFAULT
#define TM_ONION_DEFAULT 1           /* onion skin on at start              */
#endif

/* ---- screen ------------------------------------------------------------ */
#ifndef TM_MAX_SCREEN_W
#define TM_MAX_SCREEN_W 1920
#endif
#ifndef TM_MAX_SCREEN_H
#define TM_MAX_SCREEN_H 1200
#endif
#ifndef TM_MAX_DIRTY
#define TM_MAX_DIRTY 32              /* dirty rectangles per presented frame */
#endif
#ifndef TM_THUMB_SIZE
#define TM_THUMB_SIZE 72             /* frame-strip thumbnail, pixels       */
#endif
/* Coverage layers behind the canvas (app/ui/layers.c): each frame's ink,
 * as two 8-bit planes (ink and onion skin) at canvas resolution, kept for
 * the TM_CANVAS_LAYERS most recently used frames; 2 bytes a canvas pixel a
 * layer (at 1280x800, a 632-pixel canvas: 0.8 MB a layer, 9.6 MB for 12;
 * the pool is sized for a TM_MAX_SCREEN_H canvas, 2.9 MB a layer, and only
 * the part a canvas uses is touched).  A layer being prepared in idle
 * time (playback's next frame, the neighbours of the current one) takes
 * at most TM_LAYER_SLICE_SAMPLES pen samples a display frame. */
#ifndef TM_CANVAS_LAYERS
#define TM_CANVAS_LAYERS 12
#endif
/* The coverage store (app/ui/layer_store.c): every frame's layer kept
 * compact, as run-length rows of its covered pixels (2 bytes each and 4 a
 * run), so a frame not in the pool is copied back instead of drawn from
 * its strokes.  Filled and kept up to date in idle display frames; when a
 * frame does not fit, frames not kept yet are drawn from their strokes. */
/* A frame of 100 ordinary strokes takes about 96 KB at 1280x800 and
 * 167 KB at 1920x1080 (bench_render --only store). */
#ifndef TM_LAYER_STORE_BYTES
#define TM_LAYER_STORE_BYTES (32u << 20)
#endif
#ifndef TM_LAYER_SLICE_SAMPLES
#define TM_LAYER_SLICE_SAMPLES 1000
#endif
/* A thumbnail edit that would draw more pen samples than this waits for
 * the next idle display frame (app/ui/strip.c). */
#ifndef TM_THUMB_NOW_SAMPLES
#define TM_THUMB_NOW_SAMPLES 2000
#endif
/* A display frame draws the current frame's ink from its strokes whatever
 * it costs; what else it would have to draw from strokes (an onion
 * neighbour, a thumbnail not drawn yet) it draws only while the total
 * stays within this many pen samples, and leaves the rest to the idle
 * frames after it (app/ui/layers.c, strip.c): after a load or a jump the
 * onion skins and thumbnails come a few frames after the ink. */
#ifndef TM_RENDER_NOW_SAMPLES
#define TM_RENDER_NOW_SAMPLES 2000
#endif
/* An idle display frame while an onion neighbour shown is left out spends
 * up to this many pen samples on it (instead of TM_LAYER_SLICE_SAMPLES). */
#ifndef TM_ONION_LATE_SAMPLES
#define TM_ONION_LATE_SAMPLES 2500
#endif
#ifndef TM_MAX_EVENTS
#define TM_MAX_EVENTS 512            /* input events taken per display frame */
#endif

/* ---- session file ------------------------------------------------------ */
#ifndef TM_AUTOSAVE_MS
#define TM_AUTOSAVE_MS 200           /* save this long after the last change:
                                      * a finished stroke is on disk within
                                      * 0.25 s (one save per pause, not per
                                      * stroke while drawing goes on) */
#endif
#ifndef TM_IO_BUFFER
#define TM_IO_BUFFER (64 * 1024)     /* streaming buffer for save and load  */
#endif
#ifndef TM_PATH_MAX
#define TM_PATH_MAX 512
#endif

/* ---- input ----------------------------------------------------------- */
#ifndef TM_MAX_INPUT_DEVICES
#define TM_MAX_INPUT_DEVICES 8       /* pens and touch screens at once      */
#endif

/* ---- the moving hint --------------------------------------------------- */
#ifndef TM_OPERATOR_HOLD_MS
#define TM_OPERATOR_HOLD_MS 3000        /* hold on the title that opens the operator panel */
#endif
#ifndef TM_ANIMATE_MAX_LABELS
#define TM_ANIMATE_MAX_LABELS 40        /* motions offered (walk, jump, ...)   */
#endif
#ifndef TM_ANIMATE_MISREAD_MAX
#define TM_ANIMATE_MISREAD_MAX (1L << 20) /* frames x views read by the marking (a
                                         * byte each; the whole shared library
                                         * with mirrors needs 0.22 M)       */
#endif
#ifndef TM_ANIMATE_MARK_SLICE
#define TM_ANIMATE_MARK_SLICE 3000L     /* frames x views the station marks in
                                         * one idle slice (~0.75 k aarch64
                                         * instructions each: ~2.3 M)       */
#endif

/* ---- the static hint (shadow/static_hint.h) ----------------------------- */
#ifndef TM_STATIC_HINT_LIST_CAP
#define TM_STATIC_HINT_LIST_CAP 250           /* stop-list: longer posting lists are
                                          skipped by voting (uninformative,
                                          and they would make cost grow with
                                          the db); rescoring counts them     */
#endif
#ifndef TM_STATIC_HINT_MATCH_CAP
#define TM_STATIC_HINT_MATCH_CAP 6            /* a patch pair votes min(matched
                                          sketches, cap)                      */
#endif
#ifndef TM_STATIC_HINT_MATCH_MIN
#define TM_STATIC_HINT_MATCH_MIN 1            /* … if it shares at least this many   */
#endif
#ifndef TM_STATIC_HINT_VOTE_REACH
#define TM_STATIC_HINT_VOTE_REACH 30          /* px: a database patch votes only for
                                          translations within this of zero
                                          in x and y (the authors' ±30 px), so
                                          a figure is matched where it is
                                          drawn and background lines far off
                                          cannot win                          */
#endif
#ifndef TM_STATIC_HINT_AGREE_PRIOR
#define TM_STATIC_HINT_AGREE_PRIOR 12         /* a match's lines with no stroke within
                                          ~20 px weigh 1/12 of where it agrees
                                          (4: more of the undrawn figure
                                          shows, and more clutter; 16+: the
                                          shadow only retraces the strokes)  */
#endif
#ifndef TM_STATIC_HINT_SHADOW_STRENGTH
#define TM_STATIC_HINT_SHADOW_STRENGTH 255    /* level (0..255) the shadow's strongest
                                          lines reach; the station's
                                          shadow_strength setting scales it  */
#endif
#ifndef TM_STATIC_HINT_TOP
#define TM_STATIC_HINT_TOP 10                 /* images kept, aligned and blended    */
#endif
#ifndef TM_STATIC_HINT_CANDIDATES
#define TM_STATIC_HINT_CANDIDATES 128         /* best by votes, rescored exactly     */
#endif
#ifndef TM_STATIC_HINT_CANDIDATE_SHARE
#define TM_STATIC_HINT_CANDIDATE_SHARE 8      /* … holding ≥ 1/8 of the best's votes */
#endif
#ifndef TM_STATIC_HINT_MAX_IMAGES
#define TM_STATIC_HINT_MAX_IMAGES (1u << 20)  /* database figures the engine accepts */
#endif
#ifndef TM_STATIC_HINT_VOTE_BITS
#define TM_STATIC_HINT_VOTE_BITS 20           /* vote hash: 2^20 (image, bin) slots:
                                          a 30,000-figure database fills
                                          300,000 in a full query            */
#endif
#ifndef TM_STATIC_HINT_PAIR_BITS
#define TM_STATIC_HINT_PAIR_BITS 14           /* per-patch pair counter, hashed (large
                                          databases): 2^14 slots              */
#endif
#ifndef TM_STATIC_HINT_DIRECT_IMAGES
#define TM_STATIC_HINT_DIRECT_IMAGES 65536    /* up to this many figures the pair
                                          counter is one uint16 per database
                                          patch (81 per figure: 10.6 MB, only
                                          the used part is ever touched)      */
#endif
#ifndef TM_STATIC_HINT_PAIR_LIST
#define TM_STATIC_HINT_PAIR_LIST 65536        /* postings one query patch may count
                                          (direct counter)                    */
#endif
#ifndef TM_STATIC_HINT_HOT_CAP
#define TM_STATIC_HINT_HOT_CAP 65536          /* incremental ranking: hot vote slots */
#endif
#ifndef TM_STATIC_HINT_ALIGN_POINTS
#define TM_STATIC_HINT_ALIGN_POINTS 512       /* sketch points used for alignment    */
#endif
#ifndef TM_STATIC_HINT_SLICE_UNITS
#define TM_STATIC_HINT_SLICE_UNITS 5000       /* default budget of one slice (≈ 5 M
                                          aarch64 instructions)               */
#endif

/* ---- the hint database's checks in steps (shadow/hintdb_verify.c) ------ */
/* The units of work a check costs, ≈ aarch64 instructions (measured by
 * tests/bench/bench_startup, `make bench-startup`, on format 5: its edge
 * runs, gap-coded lists and key indices are checked at about twice the
 * cost a byte, posting or value of format 4's), so a step of
 * TM_DB_VERIFY_SLICE_UNITS fits a display frame beside the rest. */
#ifndef TM_DB_VERIFY_SLICE_UNITS
#define TM_DB_VERIFY_SLICE_UNITS 3300000      /* one idle slice of checks (≤ 4 M)  */
#endif
#ifndef TM_DB_VERIFY_COST_CRC_KB
#define TM_DB_VERIFY_COST_CRC_KB 2048         /* a KB checksummed with zlib       */
#endif
#ifndef TM_DB_VERIFY_COST_CRC_KB_ARMV8
#define TM_DB_VERIFY_COST_CRC_KB_ARMV8 320    /* a KB with the ARMv8 CRC32 instructions */
#endif
#define TM_DB_VERIFY_COST_RECORD 128          /* one image or clip record's fields */
#define TM_DB_VERIFY_COST_EDGE_BYTE 20        /* a byte of an edge image's stream  */
#define TM_DB_VERIFY_COST_VALUE 8             /* a float, or a patch's key index   */
#define TM_DB_VERIFY_COST_KEY 44              /* a sketch table key or directory entry */
#define TM_DB_VERIFY_COST_POSTING 28          /* a posting (a gap decoded and checked) */
#ifndef TM_DB_VERIFY_READAHEAD
#define TM_DB_VERIFY_READAHEAD (16u << 20)    /* bytes the kernel is asked to read
                                          ahead of the checksum               */
#endif
#define TM_DB_VERIFY_MAX_WAITS 30             /* steps that may find nothing read */
#define TM_DB_VERIFY_WAIT_READ (256u << 10)   /* then the bytes read anyway       */

/* ---- the moving hint (app/moving_hint.h, app/rig.h) -------------------- */
#ifndef TM_MOVING_HINT_MAX_CLIPS
#define TM_MOVING_HINT_MAX_CLIPS 512          /* clips in one motion set              */
#endif
#ifndef TM_MOVING_HINT_PREDICT_MAX
#define TM_MOVING_HINT_PREDICT_MAX 240        /* frames predicted in one call         */
#endif
#ifndef TM_RIG_MAX_POINTS
#define TM_RIG_MAX_POINTS (1u << 18)  /* samples + control points in a rig */
#endif

/* ---- the skeleton guess (motion/guess.h) -------------------------------- */
#ifndef TM_GUESS_GRID
#define TM_GUESS_GRID 128            /* mask cells on the ink box's longer side */
#endif
#ifndef TM_GUESS_KNEE_BEND
#define TM_GUESS_KNEE_BEND 0.012f    /* a knee this far (× height) off its
                                        leg's line is bent: seen from the side */
#endif
#ifndef TM_GUESS_SLICE_UNITS
#define TM_GUESS_SLICE_UNITS 5000    /* default budget of one slice (≈ 5 M
                                        aarch64 instructions)               */
#endif

/* ---- marking the skeleton (ui/skeleton_ui.c), px at 1280×800, scaled --- */
#ifndef TM_MARK_TOUCH_PX
#define TM_MARK_TOUCH_PX 24          /* a joint answers a press this near   */
#endif
#ifndef TM_MARK_LIFT_PX
#define TM_MARK_LIFT_PX 40           /* a dragged joint sits this far above
                                        the pen tip, clear of tip and hand  */
#endif
#ifndef TM_MARK_SLOP_PX
#define TM_MARK_SLOP_PX 6            /* pen travel that makes a tap a drag  */
#endif
#ifndef TM_MARK_JOINT_PX
#define TM_MARK_JOINT_PX 14          /* a joint's dot (diameter)            */
#endif

/* ---- fonts ------------------------------------------------------------- */
#ifndef TM_FONT_PATH
#define TM_FONT_PATH "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#endif
#ifndef TM_FONT_BOLD_PATH
#define TM_FONT_BOLD_PATH "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf"
#endif
#ifndef TM_GLYPH_ATLAS_W
#define TM_GLYPH_ATLAS_W 1024
#endif
#ifndef TM_GLYPH_ATLAS_H
#define TM_GLYPH_ATLAS_H 512
#endif

#endif
