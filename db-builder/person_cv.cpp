/* person_cv.cpp — see person_cv.h.  OpenCV 4 (core, imgproc); every entry
 * point catches exceptions and reports them in one sentence. */
#include "person_cv.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace {

constexpr int kSize = TM_PERSON_SIZE;
constexpr int kMinFrames = 5;           /* shorter sequences are kept whole   */
constexpr int kBorder = 8;              /* px: the crop's own frame line, which
                                           moves with the crop, is blanked for
                                           the shift estimate and is never the
                                           person                              */
constexpr int kBand = 50;               /* half width of the middle band, where
                                           a crop that follows its walker keeps
                                           them, also blanked there            */
constexpr int kNear = 10;               /* neighbours ±kNearSkip..±kNear give
                                           the room (median)                   */
constexpr int kNearSkip = 2;
constexpr int kInk = 48;                /* darkness of an edge pixel           */
constexpr double kExplained = 0.5;      /* a neighbour explains a pixel with at
                                           least half its darkness             */
constexpr int kClose = 21;              /* px: the strokes of one body join
                                           into one blob                       */
constexpr int kGrow = 2;                /* px: around the person's own pixels  */
constexpr int kMinBlob = 60;            /* px: smaller blobs are noise         */

/* Darkness (255 − grey) as float, the crop's border and its middle band
 * blanked and a Hanning window applied, for the phase correlation: what
 * is left is mostly the room, which sets the peak. */
cv::Mat shift_input(const cv::Mat &dark, const cv::Mat &window)
{
    cv::Mat f;
    dark.convertTo(f, CV_32F);
    cv::Mat inner = f(cv::Rect(kBorder, kBorder, kSize - 2 * kBorder, kSize - 2 * kBorder)).clone();
    f.setTo(0);
    inner.copyTo(f(cv::Rect(kBorder, kBorder, kSize - 2 * kBorder, kSize - 2 * kBorder)));
    f(cv::Rect(kSize / 2 - kBand, 0, 2 * kBand, kSize)).setTo(0);
    return f.mul(window);
}

/* pixel (x, y) of frame i is found at (x + s.x, y + s.y) of a frame whose
 * background moved by s relative to frame i */
cv::Mat moved(const cv::Mat &m, cv::Point2d s)
{
    cv::Mat t = (cv::Mat_<double>(2, 3) << 1, 0, -s.x, 0, 1, -s.y), out;
    cv::warpAffine(m, out, t, m.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
    return out;
}

/* The person's region of frame i: foreground pixels joined into blobs,
 * the largest near the middle and the blobs within its box. */
cv::Mat person_region(const cv::Mat &fg)
{
    cv::Mat closed, labels, stats, cents;
    cv::dilate(fg, closed, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(kClose, kClose)));
    int n = cv::connectedComponentsWithStats(closed, labels, stats, cents, 8, CV_32S);
    int best = -1;
    double best_score = 0;
    for (int l = 1; l < n; l++) {
        int area = stats.at<int>(l, cv::CC_STAT_AREA);
        if (area < kMinBlob) continue;
        /* favour the middle, where the crop keeps the person */
        double dx = std::fabs(cents.at<double>(l, 0) - kSize / 2.0) / (kSize / 2.0);
        double score = area * (1.0 - 0.3 * dx);
        if (score > best_score) { best_score = score; best = l; }
    }
    cv::Mat region = cv::Mat::zeros(fg.size(), CV_8U);
    if (best < 0) return region;
    cv::Rect box(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                 stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
    for (int l = 1; l < n; l++) {
        if (stats.at<int>(l, cv::CC_STAT_AREA) < kMinBlob && l != best) continue;
        cv::Point c((int)cents.at<double>(l, 0), (int)cents.at<double>(l, 1));
        if (l == best || box.contains(c)) region.setTo(255, labels == l);
    }
    /* the person's own pixels within the region, a little widened (the
     * anti-aliased rims of their lines) */
    cv::Mat own;
    cv::dilate(fg, own, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * kGrow + 1, 2 * kGrow + 1)));
    return region & own;
}

int person_edges(const uint8_t *const *frames, uint8_t *const *out, int n)
{
    std::vector<cv::Mat> dark(n), spread(n);
    for (int i = 0; i < n; i++) {
        cv::Mat g(kSize, kSize, CV_8U, const_cast<uint8_t *>(frames[i]));
        dark[i] = 255 - g;
        /* ±1 px: an edge found one pixel off in a neighbour still counts */
        cv::dilate(dark[i], spread[i], cv::Mat::ones(3, 3, CV_8U));
    }
    if (n < kMinFrames) {
        for (int i = 0; i < n; i++)
            if (out[i] != frames[i]) std::memcpy(out[i], frames[i], (size_t)kSize * kSize);
        return 0;
    }
    /* background shift of frame i + 1 relative to frame i, then relative
     * to frame 0 by accumulation */
    cv::Mat window;
    cv::createHanningWindow(window, cv::Size(kSize, kSize), CV_32F);
    std::vector<cv::Point2d> at(n);
    cv::Mat prev = shift_input(dark[0], window);
    for (int i = 1; i < n; i++) {
        cv::Mat cur = shift_input(dark[i], window);
        at[i] = at[i - 1] + cv::phaseCorrelate(prev, cur);
        prev = cur;
    }
    std::vector<cv::Mat> result(n);
    std::vector<cv::Mat> nb;
    std::vector<uint8_t> vals;
    for (int i = 0; i < n; i++) {
        /* the room at each pixel: the median over the neighbours
         * ±kNearSkip..±kNear, each moved by its background shift */
        nb.clear();
        for (int j = i - kNear; j <= i + kNear; j++)
            if (j >= 0 && j < n && std::abs(j - i) >= kNearSkip) nb.push_back(moved(spread[j], at[j] - at[i]));
        cv::Mat room(kSize, kSize, CV_8U, cv::Scalar(0));
        const size_t k = nb.size();
        vals.resize(k);
        for (int y = 0; y < kSize; y++)
            for (int x = 0; x < kSize; x++) {
                if (dark[i].at<uint8_t>(y, x) < kInk) continue;
                for (size_t t = 0; t < k; t++) vals[t] = nb[t].at<uint8_t>(y, x);
                std::nth_element(vals.begin(), vals.begin() + k / 2, vals.end());
                room.at<uint8_t>(y, x) = vals[k / 2];
            }
        cv::Mat own, sup;
        dark[i].convertTo(own, CV_32F);
        room.convertTo(sup, CV_32F);
        cv::Mat fg = (own >= kInk) & (sup < kExplained * own);
        /* the crop's own frame line moves with the crop, never with the room */
        cv::Mat inner = fg(cv::Rect(kBorder, kBorder, kSize - 2 * kBorder, kSize - 2 * kBorder)).clone();
        fg.setTo(0);
        inner.copyTo(fg(cv::Rect(kBorder, kBorder, kSize - 2 * kBorder, kSize - 2 * kBorder)));
        cv::Mat region = person_region(fg);
        cv::Mat g(kSize, kSize, CV_8U, const_cast<uint8_t *>(frames[i]));
        result[i] = cv::Mat(kSize, kSize, CV_8U, cv::Scalar(255));
        g.copyTo(result[i], region);
    }
    for (int i = 0; i < n; i++) std::memcpy(out[i], result[i].data, (size_t)kSize * kSize);
    return n;
}

}  // namespace

extern "C" int tm_cv_person_edges(const uint8_t *const *frames, uint8_t *const *out, int n,
                                  char *err, size_t errlen)
{
    if (n < 0 || (n > 0 && (!frames || !out))) {
        if (err && errlen) std::snprintf(err, errlen, "tm_cv_person_edges: no frames given.");
        return -1;
    }
    try {
        return person_edges(frames, out, n);
    } catch (const std::exception &e) {
        if (err && errlen) std::snprintf(err, errlen, "OpenCV failed on a sequence of edge images (%s).", e.what());
        return -1;
    }
}
