# db-builder/db.mk — builds $(BUILD)/tracemove-db, the offline database tool
# (design §2, §5).  Included from the Makefile (`include db-builder/db.mk`);
# until then: make -f Makefile -f db-builder/db.mk BUILD=build-db build-db/tracemove-db
#
# Uses the Makefile's CC, CFLAGS, PKG_CFLAGS, LDLIBS, BUILD and CORE_LIB: the
# descriptor, min-hash and file format come from app/ (libtmcore), so the
# index is built by the same code that queries it.

DB_TOOL    := $(BUILD)/tracemove-db
DB_SRC     := $(wildcard db-builder/*.c)
DB_OBJ     := $(DB_SRC:%.c=$(BUILD)/%.o)

$(DB_TOOL): $(DB_OBJ) $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -o $@ $(DB_OBJ) $(CORE_LIB) $(LDLIBS)

.PHONY: db-tool
db-tool: $(DB_TOOL)
all: $(DB_TOOL)
