/* video_cv.cpp — OpenCV 4 behind the C interface of video_cv.h: photos and
 * video frames to 300×300 figure edge images.
 *
 * C++17 stays inside this file; every entry point catches OpenCV's and the
 * standard library's exceptions and turns them into a one-sentence error.
 * Needs core, imgproc, imgcodecs, videoio (ffmpeg backend for DivX files
 * such as vtest.avi) and video (MOG2); ximgproc for EdgeDrawing when the
 * build has it (Debian 12's does).  Built with -DTM_CV_STANDALONE it is also
 * tracemove-cv-probe, a small tool the tests drive (see the end of file).
 *
 * Limits: fixed camera; a person's box must be 16 px .. the frame; frames
 * up to 8192 px a side. */
#include "video_cv.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <opencv2/videoio.hpp>
#if __has_include(<opencv2/ximgproc/edge_drawing.hpp>)
#include <opencv2/ximgproc/edge_drawing.hpp>
#define TM_CV_HAVE_ED 1
#else
#define TM_CV_HAVE_ED 0
#endif

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include <sys/stat.h>

namespace {

constexpr int kSize = TM_CV_FIGURE_SIZE;
/* The figure's height in the output: ~80 % of the frame, like the authors'
 * images, so a sketch drawn to fill the canvas lines up with it. */
constexpr double kFigureHeight = 0.8 * kSize;
constexpr double kFigureMaxWidth = 0.93 * kSize;
constexpr int kMaxSide = 8192;          /* larger frames are refused */
constexpr int kMinSide = 16;
constexpr int kMaxTrackGap = 10;        /* frames a track survives unseen */

void set_err(char *err, size_t n, const char *fmt, ...)
{
    if (!err || n == 0) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, n, fmt, ap);
    va_end(ap);
}

bool file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

bool opts_valid(const tm_cv_video_opts_t &o, char *err, size_t n,
                const char *path)
{
    if (o.frame_step < 1 || o.frame_step > 10000 || o.max_figures < 0 ||
        o.min_blob_height < kMinSide || o.min_blob_height > kMaxSide ||
        o.warmup_frames < 0 || o.warmup_frames > 100000 ||
        o.min_track_frames < 1 || o.min_track_frames > 1000 ||
        o.min_edge_length < 0 || o.min_edge_length > kSize * kSize ||
        (o.edge_method != TM_CV_EDGE_CANNY && o.edge_method != TM_CV_EDGE_DRAWING)) {
        set_err(err, n, "%s: the video options are out of range (step >= 1, "
                "min blob height 16..8192, edge method canny or drawing).", path);
        return false;
    }
    if (o.edge_method == TM_CV_EDGE_DRAWING && !TM_CV_HAVE_ED) {
        set_err(err, n, "%s: this OpenCV has no ximgproc EdgeDrawing; use the "
                "Canny edge method.", path);
        return false;
    }
    return true;
}

/* The p-th fraction quantile of a float image's values where sel is set
 * (sel may be empty: everywhere), ignoring near-zero gradients so a flat
 * background does not drag the threshold down. */
float quantile(const cv::Mat &mag, const cv::Mat &sel, double p)
{
    std::vector<float> v;
    v.reserve(mag.total() / 4);
    for (int y = 0; y < mag.rows; y++) {
        const float *m = mag.ptr<float>(y);
        const uint8_t *s = sel.empty() ? nullptr : sel.ptr<uint8_t>(y);
        for (int x = 0; x < mag.cols; x++)
            if ((!s || s[x]) && m[x] > 4.0f) v.push_back(m[x]);
    }
    if (v.empty()) return 0.0f;
    size_t k = std::min(v.size() - 1, (size_t)(p * (double)v.size()));
    std::nth_element(v.begin(), v.begin() + (long)k, v.end());
    return v[k];
}

/* Removes edge fragments (8-connected components) with fewer than
 * min_len pixels: structured edges favour long edges because people draw
 * those first (design §4.1); Canny's short bits are texture and noise. */
void drop_short_fragments(cv::Mat &edges, int min_len)
{
    if (min_len <= 1) return;
    cv::Mat labels, stats, cent;
    int n = cv::connectedComponentsWithStats(edges, labels, stats, cent, 8, CV_32S);
    std::vector<uint8_t> keep((size_t)n, 0);
    for (int i = 1; i < n; i++)
        keep[(size_t)i] = stats.at<int>(i, cv::CC_STAT_AREA) >= min_len;
    for (int y = 0; y < edges.rows; y++) {
        uint8_t *e = edges.ptr<uint8_t>(y);
        const int *l = labels.ptr<int>(y);
        for (int x = 0; x < edges.cols; x++)
            if (e[x] && !keep[(size_t)l[x]]) e[x] = 0;
    }
}

/* The affine map from source pixels to the figure frame: centre c goes to
 * the middle, scale s. */
cv::Mat figure_map(cv::Point2d c, double s)
{
    return (cv::Mat_<double>(2, 3) << s, 0, kSize / 2.0 - s * c.x,
                                      0, s, kSize / 2.0 - s * c.y);
}

/* The figure frame's edges from a grey source and (optionally) the person's
 * foreground mask, both in source pixels, under the map M (scale s).
 * Writes 300×300 dark-on-white grey into out. */
void edges_to_figure(const cv::Mat &grey_src, const cv::Mat &mask_src,
                     cv::Mat M, double s, const tm_cv_video_opts_t &o,
                     uint8_t *out)
{
    const cv::Size sz(kSize, kSize);
    cv::Mat grey = grey_src;
    /* warpAffine cannot area-average: shrink a large photo first, so fine
     * texture does not alias into fake edges. */
    if (s < 0.5) {
        cv::resize(grey_src, grey, cv::Size(), s * 2.0, s * 2.0, cv::INTER_AREA);
        M.at<double>(0, 0) = M.at<double>(1, 1) = 0.5;
        s = 0.5;
    }
    cv::Mat g;
    cv::warpAffine(grey, g, M, sz, cv::INTER_CUBIC, cv::BORDER_REPLICATE);
    /* About half a source pixel of blur: tames the codec's 8×8 block edges
     * (which upscaled would be long straight fake edges) and photo grain. */
    cv::GaussianBlur(g, g, cv::Size(0, 0), std::max(1.2, 0.5 * s));

    cv::Mat sil, region, outline;
    if (!mask_src.empty()) {
        cv::Mat m;
        cv::warpAffine(mask_src, m, M, sz, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
        /* The mask is blocky at the frame's resolution; blurring at the
         * upscale factor turns its stairs into a smooth outline. */
        cv::GaussianBlur(m, m, cv::Size(0, 0), std::max(1.0, 0.6 * s));
        cv::threshold(m, sil, 127, 255, cv::THRESH_BINARY);
        std::vector<std::vector<cv::Point>> cs;
        cv::findContours(sil, cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
        outline = cv::Mat::zeros(sz, CV_8U);
        cv::drawContours(outline, cs, -1, 255, 1, cv::LINE_8);
        /* Inner edges count only near the person: the rest of the crop is
         * other people's background. */
        int r = std::max(3, (int)std::lround(0.03 * kSize));
        cv::dilate(sil, region, cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                                          cv::Size(2 * r + 1, 2 * r + 1)));
    }

    cv::Mat dx, dy, mag;
    cv::Sobel(g, dx, CV_16S, 1, 0, 3);
    cv::Sobel(g, dy, CV_16S, 0, 1, 3);
    {
        cv::Mat fx, fy;
        dx.convertTo(fx, CV_32F);
        dy.convertTo(fy, CV_32F);
        cv::magnitude(fx, fy, mag);
    }
    float hi = std::max(20.0f, quantile(mag, region, 0.80));

    cv::Mat edges;
    if (o.edge_method == TM_CV_EDGE_DRAWING) {
#if TM_CV_HAVE_ED
        auto ed = cv::ximgproc::createEdgeDrawing();
        ed->params.MinPathLength = std::max(4, o.min_edge_length / 2);
        ed->params.Sigma = 1.0f;
        /* ED's gradient is |gx| + |gy| of a Prewitt kernel, about a third
         * of the Sobel L2 magnitude above: map the adaptive threshold. */
        ed->params.GradientThresholdValue = std::max(12, (int)(0.6f * hi / 3.0f));
        ed->params.AnchorThresholdValue = 4;
        ed->detectEdges(g);
        ed->getEdgeImage(edges);
#endif
    } else {
        cv::Canny(dx, dy, edges, 0.4 * hi, hi, true);
    }
    if (!region.empty()) edges &= region;
    if (!outline.empty()) {
        /* Inner edges hugging the outline only double it, and tie short
         * block-edge ticks to it, which then survive as "long"; cut them
         * free first, so the fragment test sees them alone. */
        cv::Mat near;
        cv::dilate(outline, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
        edges.setTo(0, near);
    }
    drop_short_fragments(edges, o.min_edge_length);
    if (!outline.empty()) edges |= outline;

    /* Ink: the outline darkest (it is what people draw first), inner edges
     * by their strength; then a slight blur for the soft 2–3 px strokes of
     * the authors' structured-edge images. */
    cv::Mat ink = cv::Mat::zeros(sz, CV_32F);
    for (int y = 0; y < kSize; y++) {
        const uint8_t *e = edges.ptr<uint8_t>(y);
        const uint8_t *ol = outline.empty() ? nullptr : outline.ptr<uint8_t>(y);
        const float *mg = mag.ptr<float>(y);
        float *k = ink.ptr<float>(y);
        for (int x = 0; x < kSize; x++) {
            if (!e[x]) continue;
            if (ol && ol[x]) k[x] = 1.0f;
            else k[x] = 0.45f + 0.55f * std::min(1.0f, mg[x] / (2.0f * hi));
        }
    }
    cv::GaussianBlur(ink, ink, cv::Size(0, 0), 0.8);
    for (int y = 0; y < kSize; y++) {
        const float *k = ink.ptr<float>(y);
        for (int x = 0; x < kSize; x++) {
            float v = std::min(0.92f, 2.4f * k[x]);
            out[y * kSize + x] = (uint8_t)std::lround(255.0f * (1.0f - v));
        }
    }
}

/* The scale that makes a w × h person box ~80 % of the frame tall, unless
 * that makes it too wide. */
double figure_scale(double w, double h)
{
    double s = kFigureHeight / h;
    if (w * s > kFigureMaxWidth) s = kFigureMaxWidth / w;
    return s;
}

struct track_t {
    int id;
    double cx, cy, h;
    int last_frame;
    int seen;
};

struct pending_t {
    std::vector<uint8_t> img;
    tm_cv_figure_info_t info;
};

} // namespace

struct tm_cv_video {
    std::string path;
    tm_cv_video_opts_t o{};
    cv::VideoCapture cap;
    cv::Ptr<cv::BackgroundSubtractorMOG2> bg;
    cv::Size frame_size;
    int frame_index = 0;    /* index of the next frame to decode */
    int emitted = 0;
    int next_track = 1;
    bool ended = false;
    std::vector<track_t> tracks;
    std::deque<pending_t> queue;
    cv::Mat frame, fg, labels, stats, centroids, open_k, close_k;
};

extern "C" void tm_cv_video_opts_default(tm_cv_video_opts_t *o)
{
    if (!o) return;
    o->frame_step = 2;
    o->max_figures = 0;
    o->min_blob_height = 40;
    o->warmup_frames = 30;
    o->min_track_frames = 3;
    o->min_edge_length = 24;
    o->edge_method = TM_CV_EDGE_CANNY;
}

extern "C" int tm_cv_have_edge_drawing(void) { return TM_CV_HAVE_ED; }

static bool open_capture(cv::VideoCapture &cap, const std::string &path)
{
    /* The ffmpeg backend only: it is the one that decodes DivX/XviD, and
     * the others (GStreamer) print warnings of their own on a bad file
     * instead of failing quietly with our one sentence. */
    return cap.open(path, cv::CAP_FFMPEG);
}

extern "C" int tm_cv_video_open(tm_cv_video_t **out, const char *path,
                                const tm_cv_video_opts_t *o, char *err, size_t errlen)
{
    if (out) *out = nullptr;
    if (!out || !path || !*path) {
        set_err(err, errlen, "tm_cv_video_open: no video path was given.");
        return -1;
    }
    if (!file_exists(path)) {
        set_err(err, errlen, "%s: no such video file.", path);
        return -1;
    }
    tm_cv_video_t *v = nullptr;
    try {
        v = new tm_cv_video();
        v->path = path;
        if (o) v->o = *o; else tm_cv_video_opts_default(&v->o);
        if (!opts_valid(v->o, err, errlen, path)) { delete v; return -1; }
        if (!open_capture(v->cap, v->path)) {
            set_err(err, errlen, "%s: OpenCV cannot decode this file as a video "
                    "(not a video, or no codec for it in this build).", path);
            delete v;
            return -1;
        }
        cv::Mat f;
        if (!v->cap.read(f) || f.empty()) {
            set_err(err, errlen, "%s: the video has no frames that can be decoded.", path);
            delete v;
            return -1;
        }
        if (f.cols < kMinSide || f.rows < kMinSide || f.cols > kMaxSide || f.rows > kMaxSide) {
            set_err(err, errlen, "%s: frames of %d x %d pixels are outside the "
                    "16..8192 pixels this tool accepts.", path, f.cols, f.rows);
            delete v;
            return -1;
        }
        if (f.rows < v->o.min_blob_height) {
            set_err(err, errlen, "%s: frames are %d pixels tall, less than the "
                    "minimum person height of %d.", path, f.rows, v->o.min_blob_height);
            delete v;
            return -1;
        }
        v->frame_size = f.size();
        /* Shadows are detected (value 127) so they can be thrown away: a
         * shadow glued to the feet would make the silhouette wrong. */
        v->bg = cv::createBackgroundSubtractorMOG2(500, 16.0, true);
        /* Warm-up: learn the background from the first frames, then start
         * over at frame 0, so people in the opening frames are found too. */
        int n = 0;
        cv::Mat g = f;
        do {
            v->bg->apply(g, v->fg);
            n++;
        } while (n < v->o.warmup_frames && v->cap.read(g) && !g.empty());
        if (n > 1) {
            v->cap.release();
            if (!open_capture(v->cap, v->path)) {
                set_err(err, errlen, "%s: the video could not be reopened after "
                        "the background warm-up.", path);
                delete v;
                return -1;
            }
        } else {
            v->frame = f;   /* a one-frame video: keep the frame we have */
        }
        int hmin = v->o.min_blob_height;
        v->open_k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
        /* Taller than wide: joins a person's head, torso and legs where the
         * clothes match the background, without gluing neighbours together. */
        v->close_k = cv::getStructuringElement(cv::MORPH_ELLIPSE,
            cv::Size(std::max(3, hmin / 10) | 1, std::max(5, hmin / 4) | 1));
    } catch (const std::exception &e) {
        set_err(err, errlen, "%s: OpenCV failed while opening the video (%s).", path, e.what());
        delete v;
        return -1;
    }
    *out = v;
    return 0;
}

/* Matches this frame's blobs to tracks (greedy, nearest first) and returns
 * each blob's track index. */
static std::vector<int> track_blobs(tm_cv_video_t *v, const std::vector<cv::Rect> &boxes)
{
    struct cand_t { double cost; int blob, track; };
    std::vector<cand_t> c;
    for (size_t b = 0; b < boxes.size(); b++) {
        const cv::Rect &r = boxes[b];
        double cx = r.x + r.width / 2.0, cy = r.y + r.height / 2.0;
        for (size_t t = 0; t < v->tracks.size(); t++) {
            const track_t &tr = v->tracks[t];
            double ratio = r.height / tr.h;
            if (ratio < 0.6 || ratio > 1.6) continue;
            int gap = v->frame_index - tr.last_frame;
            /* A walker at 10 fps moves under a tenth of their height a
             * frame; the blob's centre jitters by about as much.  Allow
             * more the longer the track was unseen. */
            double reach = tr.h * std::min(1.0, 0.15 + 0.08 * gap);
            double d = std::hypot(cx - tr.cx, cy - tr.cy);
            if (d < reach) c.push_back({d / tr.h, (int)b, (int)t});
        }
    }
    std::sort(c.begin(), c.end(), [](const cand_t &a, const cand_t &b) { return a.cost < b.cost; });
    std::vector<int> blob_track(boxes.size(), -1);
    std::vector<uint8_t> used(v->tracks.size(), 0);
    for (const cand_t &k : c) {
        if (blob_track[(size_t)k.blob] >= 0 || used[(size_t)k.track]) continue;
        blob_track[(size_t)k.blob] = k.track;
        used[(size_t)k.track] = 1;
    }
    for (size_t b = 0; b < boxes.size(); b++) {
        const cv::Rect &r = boxes[b];
        if (blob_track[b] < 0) {
            v->tracks.push_back({v->next_track++, 0, 0, (double)r.height, 0, 0});
            blob_track[b] = (int)v->tracks.size() - 1;
        }
        track_t &tr = v->tracks[(size_t)blob_track[b]];
        tr.cx = r.x + r.width / 2.0;
        tr.cy = r.y + r.height / 2.0;
        tr.h = 0.5 * tr.h + 0.5 * r.height;   /* smoothed: blobs flicker */
        tr.last_frame = v->frame_index;
        tr.seen++;
    }
    return blob_track;
}

/* Area over convex-hull area of a blob: one person is compact (> ~0.7);
 * two people overlapping on a diagonal leave a large concave notch. */
static double solidity(const cv::Mat &blob, int area)
{
    std::vector<std::vector<cv::Point>> cs;
    cv::findContours(blob, cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    double hull_area = 0;
    for (const auto &c : cs) {
        std::vector<cv::Point> h;
        cv::convexHull(c, h);
        hull_area = std::max(hull_area, cv::contourArea(h));
    }
    return hull_area > 0 ? area / hull_area : 0.0;
}

/* True when the blob's top outline has two heads: a second summit at
 * least a quarter body height to the side, in the upper 60 %, with a
 * valley between the two deeper than an eighth of the height.  That is two
 * people walking side by side or one behind the other (the MOG2 mask joins
 * them); a person's own arm or bag makes no such valley. */
static bool two_heads(const cv::Mat &blob)
{
    const int w = blob.cols, h = blob.rows;
    std::vector<int> top((size_t)w, h);
    for (int x = 0; x < w; x++)
        for (int y = 0; y < h; y++)
            if (blob.at<uint8_t>(y, x)) { top[(size_t)x] = y; break; }
    int x1 = (int)(std::min_element(top.begin(), top.end()) - top.begin());
    for (int x2 = 0; x2 < w; x2++) {
        if (std::abs(x2 - x1) < h / 4 || top[(size_t)x2] > 0.6 * h) continue;
        int lo = std::min(x1, x2), hi = std::max(x1, x2), valley = 0;
        for (int x = lo; x <= hi; x++) valley = std::max(valley, top[(size_t)x]);
        if (valley - top[(size_t)x2] > h / 8) return true;
    }
    return false;
}

/* Finds the person blobs in the current frame (v->frame, index
 * v->frame_index) and queues a figure for each tracked one. */
static void process_frame(tm_cv_video_t *v)
{
    cv::Mat bin;
    cv::threshold(v->fg, bin, 200, 255, cv::THRESH_BINARY);   /* drop shadows */
    cv::morphologyEx(bin, bin, cv::MORPH_OPEN, v->open_k);
    cv::morphologyEx(bin, bin, cv::MORPH_CLOSE, v->close_k);
    int n = cv::connectedComponentsWithStats(bin, v->labels, v->stats, v->centroids, 8, CV_32S);

    const int W = v->frame_size.width, H = v->frame_size.height;
    const int hmin = v->o.min_blob_height;
    std::vector<cv::Rect> boxes;
    std::vector<int> label_of;
    for (int i = 1; i < n; i++) {
        cv::Rect r(v->stats.at<int>(i, cv::CC_STAT_LEFT), v->stats.at<int>(i, cv::CC_STAT_TOP),
                   v->stats.at<int>(i, cv::CC_STAT_WIDTH), v->stats.at<int>(i, cv::CC_STAT_HEIGHT));
        int area = v->stats.at<int>(i, cv::CC_STAT_AREA);
        double aspect = (double)r.height / std::max(1, r.width);
        bool border = r.x <= 1 || r.y <= 1 || r.x + r.width >= W - 1 || r.y + r.height >= H - 1;
        /* A standing person: tall enough, taller than wide but not a pole,
         * reasonably solid, wholly inside the frame (a cut-off person would
         * be normalised to the wrong height). */
        if (r.height < hmin || r.height > 0.9 * H || aspect < 1.3 || aspect > 5.0 ||
            area < 0.3 * r.width * r.height || border)
            continue;
        cv::Mat blob = v->labels(r) == i;
        double sol = solidity(blob, area);
        if (sol < 0.5 || two_heads(blob)) continue;
        boxes.push_back(r);
        label_of.push_back(i);
    }
    std::vector<int> bt = track_blobs(v, boxes);
    std::vector<int> ids(boxes.size()), seen(boxes.size());
    for (size_t b = 0; b < boxes.size(); b++) {
        ids[b] = v->tracks[(size_t)bt[b]].id;
        seen[b] = v->tracks[(size_t)bt[b]].seen;
    }
    v->tracks.erase(std::remove_if(v->tracks.begin(), v->tracks.end(), [v](const track_t &t) {
        return v->frame_index - t.last_frame > kMaxTrackGap * v->o.frame_step; }), v->tracks.end());

    cv::Mat grey;
    for (size_t b = 0; b < boxes.size(); b++) {
        const cv::Rect &r = boxes[b];
        double cx = r.x + r.width / 2.0, cy = r.y + r.height / 2.0;
        if (seen[b] < v->o.min_track_frames) continue;
        if (grey.empty()) {
            if (v->frame.channels() == 1) grey = v->frame;
            else cv::cvtColor(v->frame, grey, cv::COLOR_BGR2GRAY);
        }
        double s = figure_scale(r.width, r.height);
        /* Only the part of the frame that lands in the 300×300 window is
         * warped: cut it out first (the crop with its margin). */
        double half = kSize / 2.0 / s + 2.0;
        cv::Rect win((int)std::floor(cx - half), (int)std::floor(cy - half),
                     (int)std::ceil(2 * half), (int)std::ceil(2 * half));
        win &= cv::Rect(0, 0, W, H);
        cv::Mat mask = (v->labels(win) == label_of[b]);
        {
            /* Fill holes (a bag, a gap between the arm and the torso that
             * is background-coloured) so only the outer outline is drawn. */
            std::vector<std::vector<cv::Point>> cs;
            cv::findContours(mask.clone(), cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
            cv::drawContours(mask, cs, -1, 255, cv::FILLED);
        }
        pending_t p;
        p.img.resize((size_t)kSize * kSize);
        edges_to_figure(grey(win), mask, figure_map({cx - win.x, cy - win.y}, s), s, v->o, p.img.data());
        p.info.frame = v->frame_index;
        p.info.x = r.x; p.info.y = r.y; p.info.w = r.width; p.info.h = r.height;
        p.info.blob_id = ids[b];
        v->queue.push_back(std::move(p));
    }
}

extern "C" int tm_cv_video_next(tm_cv_video_t *v, uint8_t out[TM_CV_FIGURE_SIZE * TM_CV_FIGURE_SIZE],
                                tm_cv_figure_info_t *info, char *err, size_t errlen)
{
    if (!v || !out) {
        set_err(err, errlen, "tm_cv_video_next: no open video or no output image.");
        return -1;
    }
    try {
        while (v->queue.empty()) {
            if (v->ended || (v->o.max_figures && v->emitted >= v->o.max_figures)) return 0;
            if (v->frame.empty() && !v->cap.read(v->frame)) { v->ended = true; return 0; }
            if (v->frame.empty()) { v->ended = true; return 0; }
            if (v->frame.size() != v->frame_size) {
                set_err(err, errlen, "%s: frame %d is %d x %d, not %d x %d like the "
                        "first frame.", v->path.c_str(), v->frame_index, v->frame.cols,
                        v->frame.rows, v->frame_size.width, v->frame_size.height);
                return -1;
            }
            /* The model learns from every frame; figures are looked for on
             * every step-th one (nearby frames are near-duplicates). */
            v->bg->apply(v->frame, v->fg);
            if (v->frame_index % v->o.frame_step == 0) process_frame(v);
            v->frame.release();
            v->frame_index++;
        }
    } catch (const std::exception &e) {
        set_err(err, errlen, "%s: OpenCV failed at frame %d (%s).", v->path.c_str(),
                v->frame_index, e.what());
        return -1;
    }
    if (v->o.max_figures && v->emitted >= v->o.max_figures) return 0;
    pending_t &p = v->queue.front();
    std::memcpy(out, p.img.data(), p.img.size());
    if (info) *info = p.info;
    v->queue.pop_front();
    v->emitted++;
    return 1;
}

extern "C" int tm_cv_video_frames_read(const tm_cv_video_t *v)
{
    return v ? v->frame_index : 0;
}

extern "C" void tm_cv_video_close(tm_cv_video_t *v)
{
    delete v;
}

extern "C" int tm_cv_photo_edges(const char *path, const tm_cv_rect_t *crop,
                                 const tm_cv_video_opts_t *o,
                                 uint8_t out[TM_CV_FIGURE_SIZE * TM_CV_FIGURE_SIZE],
                                 char *err, size_t errlen)
{
    if (!path || !*path || !out) {
        set_err(err, errlen, "tm_cv_photo_edges: no photo path or no output image.");
        return -1;
    }
    if (!file_exists(path)) {
        set_err(err, errlen, "%s: no such photo file.", path);
        return -1;
    }
    tm_cv_video_opts_t op;
    if (o) op = *o; else tm_cv_video_opts_default(&op);
    if (!opts_valid(op, err, errlen, path)) return -1;
    try {
        /* OpenCV itself refuses to decode more than 2^30 pixels
         * (OPENCV_IO_MAX_IMAGE_PIXELS); sides are checked below. */
        cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
        if (grey.empty()) {
            set_err(err, errlen, "%s: OpenCV cannot read this file as an image.", path);
            return -1;
        }
        if (grey.cols < kMinSide || grey.rows < kMinSide || grey.cols > kMaxSide || grey.rows > kMaxSide) {
            set_err(err, errlen, "%s: a photo of %d x %d pixels is outside the "
                    "16..8192 pixels this tool accepts.", path, grey.cols, grey.rows);
            return -1;
        }
        double s;
        cv::Point2d c;
        if (crop) {
            cv::Rect r(crop->x, crop->y, crop->w, crop->h);
            if (r.width < kMinSide || r.height < kMinSide ||
                (r & cv::Rect(0, 0, grey.cols, grey.rows)) != r) {
                set_err(err, errlen, "%s: the crop %d,%d %dx%d is not inside the "
                        "%d x %d photo (or smaller than 16 pixels).", path, crop->x,
                        crop->y, crop->w, crop->h, grey.cols, grey.rows);
                return -1;
            }
            s = figure_scale(r.width, r.height);
            c = {r.x + r.width / 2.0, r.y + r.height / 2.0};
        } else {
            /* The whole photo fitted into the frame, as an edge-image
             * folder's pictures are. */
            s = (double)kSize / std::max(grey.cols, grey.rows);
            c = {grey.cols / 2.0, grey.rows / 2.0};
        }
        edges_to_figure(grey, cv::Mat(), figure_map(c, s), s, op, out);
    } catch (const std::exception &e) {
        set_err(err, errlen, "%s: OpenCV failed on this photo (%s).", path, e.what());
        return -1;
    }
    return 0;
}

#ifdef TM_CV_STANDALONE
/* tracemove-cv-probe — the module as a command, for tests and for looking
 * at what the builder would get:
 *   tracemove-cv-probe video FILE OUTDIR [--max N] [--step N] [--min-height PX]
 *                                        [--edges canny|drawing]
 *   tracemove-cv-probe photo FILE OUT.png [--crop X,Y,W,H] [--edges canny|drawing]
 * A video writes OUTDIR/fig-NNNN.png and one line per figure
 * ("fig-0001.png frame F blob B box X,Y,W,H"), then "N figures from M
 * frames".  Errors: one line on stderr, exit status 1. */
#include <opencv2/core/utils/logger.hpp>

#include <cerrno>
#include <cstdlib>

static int usage(void)
{
    std::fprintf(stderr, "usage: tracemove-cv-probe video FILE OUTDIR [--max N] [--step N] "
                 "[--min-height PX] [--edges canny|drawing] | photo FILE OUT.png "
                 "[--crop X,Y,W,H] [--edges canny|drawing]\n");
    return 2;
}

static bool write_png(const std::string &path, const uint8_t *img)
{
    cv::Mat m(kSize, kSize, CV_8U, const_cast<uint8_t *>(img));
    try { return cv::imwrite(path, m); } catch (const cv::Exception &) { return false; }
}

int main(int argc, char **argv)
{
    if (argc < 4) return usage();
    std::string mode = argv[1];
    const char *file = argv[2], *dest = argv[3];
    tm_cv_video_opts_t o;
    tm_cv_video_opts_default(&o);
    tm_cv_rect_t crop{};
    bool have_crop = false;
    for (int i = 4; i < argc; i++) {
        std::string a = argv[i];
        if (i + 1 >= argc) return usage();
        const char *val = argv[++i];
        if (a == "--max") o.max_figures = std::atoi(val);
        else if (a == "--step") o.frame_step = std::atoi(val);
        else if (a == "--min-height") o.min_blob_height = std::atoi(val);
        else if (a == "--edges") {
            if (!std::strcmp(val, "canny")) o.edge_method = TM_CV_EDGE_CANNY;
            else if (!std::strcmp(val, "drawing")) o.edge_method = TM_CV_EDGE_DRAWING;
            else return usage();
        } else if (a == "--crop") {
            if (std::sscanf(val, "%d,%d,%d,%d", &crop.x, &crop.y, &crop.w, &crop.h) != 4) return usage();
            have_crop = true;
        } else return usage();
    }
    /* OpenCV's own warnings (e.g. ffmpeg probing a non-video) would add
     * lines to the one-line error. */
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    char err[512];
    std::vector<uint8_t> img((size_t)kSize * kSize);
    if (mode == "photo") {
        if (tm_cv_photo_edges(file, have_crop ? &crop : nullptr, &o, img.data(), err, sizeof err) != 0) {
            std::fprintf(stderr, "tracemove-cv-probe: %s\n", err);
            return 1;
        }
        if (!write_png(dest, img.data())) {
            std::fprintf(stderr, "tracemove-cv-probe: %s: cannot write the PNG.\n", dest);
            return 1;
        }
        std::printf("%s\n", dest);
        return 0;
    }
    if (mode != "video") return usage();
    if (mkdir(dest, 0777) != 0 && errno != EEXIST) {
        std::fprintf(stderr, "tracemove-cv-probe: %s: cannot create the output folder (%s).\n",
                     dest, std::strerror(errno));
        return 1;
    }
    tm_cv_video_t *v;
    if (tm_cv_video_open(&v, file, &o, err, sizeof err) != 0) {
        std::fprintf(stderr, "tracemove-cv-probe: %s\n", err);
        return 1;
    }
    tm_cv_figure_info_t info;
    int n = 0, r;
    while ((r = tm_cv_video_next(v, img.data(), &info, err, sizeof err)) == 1) {
        char name[32];
        std::snprintf(name, sizeof name, "fig-%04d.png", ++n);
        if (!write_png(std::string(dest) + "/" + name, img.data())) {
            std::fprintf(stderr, "tracemove-cv-probe: %s/%s: cannot write the PNG.\n", dest, name);
            tm_cv_video_close(v);
            return 1;
        }
        std::printf("%s frame %d blob %d box %d,%d,%d,%d\n", name, info.frame, info.blob_id,
                    info.x, info.y, info.w, info.h);
    }
    int frames = tm_cv_video_frames_read(v);
    tm_cv_video_close(v);
    if (r < 0) {
        std::fprintf(stderr, "tracemove-cv-probe: %s\n", err);
        return 1;
    }
    std::printf("%d figures from %d frames\n", n, frames);
    return 0;
}
#endif
