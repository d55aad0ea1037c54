// Placeholder until the renderer lands: video capture says clearly that it is unavailable.
#include "app/video_capture.h"

#include "engine/errors.h"

namespace skystop::app {
struct VideoCapture::Impl {};
VideoCapture::VideoCapture(const VideoOptions&, const Trial&) {
  throw InputError("--video: offscreen video capture is not available in this build yet");
}
VideoCapture::~VideoCapture() = default;
void VideoCapture::Frame(const Trial&) {}
void VideoCapture::Finish(const Trial&) {}
}  // namespace skystop::app
