#pragma once
// Offscreen video capture of a running trial: frames at fixed sim-time intervals, rendered
// by the shared GL renderer into an OSMesa buffer and encoded to H.264 by ffmpeg.

#include "engine/trial.h"

#include <memory>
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
};

/// Validates everything up front (throws InputError), then takes frames as the trial runs.
class VideoCapture {
 public:
  VideoCapture(const VideoOptions& options, const Trial& trial);
  ~VideoCapture();
  /// Renders a frame if sim time has reached the next frame time.
  void Frame(const Trial& trial);
  /// Finishes the file (renamed into place only now).
  void Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skystop::app
