# db-builder/video.mk — video and photo edges with OpenCV 4.
# Included by db-builder/db.mk; on its own:
#   make -f Makefile -f db-builder/video.mk BUILD=build-cv build-cv/tracemove-cv-probe
#
# Uses the Makefile's BUILD, CXX, PKG_CONFIG and OPT.  Defines:
#   VIDEO_OBJ     $(BUILD)/db-builder/video_cv.o and person_cv.o, linked into tracemove-db
#   VIDEO_LIBS    OpenCV's link line (for tracemove-db's link only)
#   VIDEO_CFLAGS  -DTM_HAVE_OPENCV=1 (for the db-builder's C files)
#   CV_PROBE      $(BUILD)/tracemove-cv-probe, the tool tests/unit/test_video_cv.c runs
#   DEB_OPENCV    the Debian package that provides it all
# Without OpenCV (pkg-config finds no opencv4, e.g. a cross build) the first
# three are empty: the db-builder builds without video support and says so
# when --video is used, and the probe's test skips.

DEB_OPENCV   := libopencv-dev
CV_PROBE     := $(BUILD)/tracemove-cv-probe
VIDEO_HAVE   := $(shell $(PKG_CONFIG) --exists opencv4 2>/dev/null && echo 1)

ifeq ($(VIDEO_HAVE),1)
  VIDEO_CXXFLAGS := -std=c++17 $(OPT) -Wall -Wextra -Wshadow -Idb-builder \
                    $(shell $(PKG_CONFIG) --cflags opencv4)
  VIDEO_OBJ    := $(BUILD)/db-builder/video_cv.o $(BUILD)/db-builder/person_cv.o
  # opencv4.pc names every module (~60 libraries); --as-needed keeps only
  # the few this file calls, so the tool does not load the rest at startup.
  VIDEO_LIBS   := -Wl,--as-needed $(shell $(PKG_CONFIG) --libs opencv4) -Wl,--no-as-needed -lstdc++
  VIDEO_CFLAGS := -DTM_HAVE_OPENCV=1

$(BUILD)/db-builder/video_cv.o: db-builder/video_cv.cpp db-builder/video_cv.h
	@mkdir -p $(dir $@)
	$(CXX) $(VIDEO_CXXFLAGS) -c $< -o $@

$(BUILD)/db-builder/person_cv.o: db-builder/person_cv.cpp db-builder/person_cv.h
	@mkdir -p $(dir $@)
	$(CXX) $(VIDEO_CXXFLAGS) -c $< -o $@

$(CV_PROBE): db-builder/video_cv.cpp db-builder/video_cv.h
	@mkdir -p $(dir $@)
	$(CXX) $(VIDEO_CXXFLAGS) -DTM_CV_STANDALONE -o $@ $< $(VIDEO_LIBS)
else
  VIDEO_OBJ    :=
  VIDEO_LIBS   :=
  VIDEO_CFLAGS :=

$(CV_PROBE):
	@echo "video.mk: OpenCV 4 not found (pkg-config opencv4); install $(DEB_OPENCV) to build $@."
endif

.PHONY: cv-probe
cv-probe: $(CV_PROBE)
