#pragma once
// Video capture: RGB frames piped to an `ffmpeg` child process (libx264, yuv420p), or PNG
// frames into a directory. Everything is written under a temporary name next to the target
// and renamed on Finish(); a writer destroyed without Finish() (an abort, an exception)
// deletes what it wrote, so no partial file is ever left behind.
//
// Frames are queued (bounded) and written by a worker thread, so rendering the next frame
// overlaps with the pipe write and with ffmpeg's encoding in its own process.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace skystop::render {

/// Parses "WxH" (W, H even, 16..7680). Throws InputError naming `field`.
void ParseVideoSize(const std::string& s, int* width, int* height, const std::string& field = "--size");

/// Capture settings.
struct VideoOptions {
  std::string path;        ///< FILE.mp4 (ffmpeg mode) or a directory (frames mode)
  int width = 1280, height = 720;  ///< even, 16..7680
  double fps = 30.0;       ///< (0, 240]
  bool frames_dir = false; ///< true: write path/frame_000000.png ... instead of a video
  int crf = 23;            ///< x264 quality (0..51, lower is better; 23 is x264's default)
  /// x264 speed preset (ultrafast .. placebo). superfast: on two cores shared with llvmpipe,
  /// veryfast's encoder took a 1280x720 capture below 30 fps; superfast costs a third less
  /// CPU per frame for files about 1.5x the size at the same crf (docs/performance.md, the capture figures).
  std::string preset = "superfast";
  int queue_frames = 4;    ///< frames buffered between the caller and the writer thread
  std::string ffmpeg = "ffmpeg";  ///< program name (searched on PATH) or a path
};

/// Writes a video (or PNG frames) from RGB frames, rows top-down, width*height*3 bytes.
class VideoWriter {
 public:
  /// Checks the options up front and starts ffmpeg. Throws InputError for a bad size or fps,
  /// an unwritable target directory, an existing non-empty frames directory, or no ffmpeg.
  explicit VideoWriter(const VideoOptions& options);
  /// Without Finish(): stops ffmpeg and deletes the temporary output.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Queues one frame (copied). Blocks only while the queue is full. Throws
  /// std::runtime_error if the encoder has failed (ffmpeg died, disk full).
  void Write(const uint8_t* rgb);
  /// Flushes, waits for ffmpeg, and moves the result into place. Throws std::runtime_error
  /// on an encoder failure (the temporary output is deleted).
  void Finish();
  /// Deletes the temporary output and stops the encoder (what the destructor does).
  void Abort();

  /// Called on the caller's thread after each Write with the number of frames queued so far
  /// (progress reporting is the caller's job; this is the hook).
  void set_progress(std::function<void(int64_t frames)> cb);
  int64_t frames_written() const;  ///< frames handed to ffmpeg / written as PNG
  const VideoOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skystop::render
