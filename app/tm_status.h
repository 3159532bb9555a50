/* tm_status.h — one helper for the status enums of the motion pipeline
 * (bvh.h, motion_prep.h, moving_hint.h): each module lists its statuses
 * once as an X-macro LIST(X) of X(ID, "text"), and these macros make the
 * enum and the status → text lookup from that list, so every module has
 * the same lookup and a test can assert which status fired.
 *
 *   typedef enum { MY_LIST(TM_STATUS_ENUM_ITEM) } my_status_t;
 *   TM_STATUS_TEXT_DEFINE(my_status_text, my_status_t, MY_LIST)
 *
 * The generated function returns the list's text, or TM_STATUS_UNKNOWN_TEXT
 * for a value outside the list.  Header only; no dependencies. */
#ifndef TM_STATUS_H
#define TM_STATUS_H

#define TM_STATUS_UNKNOWN_TEXT "unknown status"

#define TM_STATUS_ENUM_ITEM(id, text) id,
#define TM_STATUS_TEXT_ITEM(id, text) text,

/* Defines `const char *fn(type status)` from the X-macro LIST. */
#define TM_STATUS_TEXT_DEFINE(fn, type, LIST)                               \
    const char *fn(type status)                                             \
    {                                                                       \
        static const char *const text[] = { LIST(TM_STATUS_TEXT_ITEM) };    \
        if ((unsigned)status >= sizeof text / sizeof text[0])               \
            return TM_STATUS_UNKNOWN_TEXT;                                  \
        return text[status];                                                \
    }

#endif
