#pragma once
// Offscreen video capture of a running trial: frames at fixed sim-time intervals, rendered
// by the shared GL renderer into an OSMesa buffer and encoded to H.264 by ffmpeg.

#include "engine/render/video.h"
#include "engine/trial.h"

#include <limits>
#include <memory>
#include <utility>
#include <vector>
#include <string>

namespace skystop::app {

struct VideoOptions {
  std::string mp4;         ///< output MP4 (or empty)
  std::string frames_dir;  ///< output PNG directory (or empty)
  std::string size = "1280x720";
  double fps = 30;
  std::string camera = "follow";
  bool progress = true;
  bool legend = false;     ///< draw the legend of the safety overlay's symbols
  std::string operator_name;  ///< a played session's operator: the HUD says "operator NAME"
  float top_window = 20;   ///< the top camera's window (m, centred on the vehicle; 0: the arena)
  /// Only sim time [from, to] is rendered (--from, --to).
  double from = 0, to = std::numeric_limits<double>::infinity();
  /// > 0: only what lies within this many seconds of a stop, from that long before it was
  /// issued to that long after control was returned (--around-stops); AroundStops() gives
  /// the stops, from a first flight of the same trial.
  double around_stops = 0;
  std::string preset = render::VideoOptions().preset;  ///< x264 preset (--x264-preset)
  int crf = render::VideoOptions().crf;  ///< x264 quality, 0..51, lower is better (--crf)
};

/// Validates everything up front (throws InputError), then takes frames as the trial runs.
class VideoCapture {
 public:
  VideoCapture(const VideoOptions& options, const Trial& trial);
  ~VideoCapture();
  /// With around_stops: the stops of the trial to be flown (the same trial flown once
  /// before, without video: it flies the same). Throws InputError when it has none.
  void AroundStops(const TrialSummary& flown);
  /// Renders a frame if sim time has reached the next frame time (and lies in a window).
  void Frame(const Trial& trial);
  /// Finishes the file (renamed into place only now).
  void Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skystop::app
