// PNG folders and Motion-JPEG videos of rendered frames.
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>

#include "flyloc/core/error.hpp"
#include "flyloc/render/renderer.hpp"

namespace flyloc::render {
namespace {

cv::Mat wrap(const ImageBGR& im) {
  return cv::Mat(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data.data()));
}

}  // namespace

void write_frames_png(const std::string& folder, const std::vector<RenderedFrame>& frames) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw InputError(folder, 0, "", "cannot create the folder: " + ec.message());
  for (const RenderedFrame& f : frames) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", f.frame);
    const std::string path = (std::filesystem::path(folder) / name).string();
    bool ok = false;
    try {
      ok = !f.image.empty() && cv::imwrite(path, wrap(f.image));
    } catch (const cv::Exception& e) {
      throw InputError(path, 0, "", std::string("cannot write the image: ") + e.what());
    }
    if (!ok) throw InputError(path, 0, "", "cannot write the image");
  }
}

struct VideoFileWriter::Impl {
  std::string path;
  double fps = 0;
  int width = 0, height = 0;
  cv::VideoWriter writer;
};

VideoFileWriter::VideoFileWriter(std::string path, double fps) : impl_(std::make_unique<Impl>()) {
  if (!(fps > 0)) throw InputError(path, 0, "", "frame rate must be positive");
  impl_->path = std::move(path);
  impl_->fps = fps;
}

VideoFileWriter::~VideoFileWriter() = default;

void VideoFileWriter::write(const RenderedFrame& f) {
  Impl& v = *impl_;
  if (!v.writer.isOpened()) {
    try {
      v.writer.open(v.path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), v.fps,
                    cv::Size(f.image.width, f.image.height), true);
    } catch (const cv::Exception& e) {
      throw InputError(v.path, 0, "", std::string("cannot open the video for writing: ") + e.what());
    }
    if (!v.writer.isOpened()) throw InputError(v.path, 0, "", "cannot open the video for writing (MJPG .avi)");
    v.width = f.image.width;
    v.height = f.image.height;
  }
  if (f.image.width != v.width || f.image.height != v.height) {
    throw InputError(v.path, 0, "", "frame " + std::to_string(f.frame) + " has a different size");
  }
  v.writer.write(wrap(f.image));
}

void VideoFileWriter::close() {
  if (!impl_->writer.isOpened()) throw InputError(impl_->path, 0, "", "no frames to write");
  impl_->writer.release();
}

void write_video(const std::string& path, const std::vector<RenderedFrame>& frames, double fps) {
  if (frames.empty()) throw InputError(path, 0, "", "no frames to write");
  VideoFileWriter writer(path, fps);
  for (const RenderedFrame& f : frames) writer.write(f);
  writer.close();
}

ImageBGR read_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, 0, "", "file not found");
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, "", std::string("cannot read the image: ") + e.what());
  }
  if (m.empty()) throw InputError(path, 0, "", "cannot read the image");
  ImageBGR im(m.cols, m.rows);
  cv::Mat dst(m.rows, m.cols, CV_8UC3, im.data.data());
  m.copyTo(dst);
  return im;
}

VideoInfo read_video_info(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, 0, "", "file not found");
  cv::VideoCapture cap(path);
  if (!cap.isOpened()) throw InputError(path, 0, "", "cannot open the video");
  VideoInfo info;
  info.fps = cap.get(cv::CAP_PROP_FPS);
  cv::Mat m;
  while (cap.read(m)) {
    if (info.frames == 0) {
      info.width = m.cols;
      info.height = m.rows;
    }
    ++info.frames;
  }
  return info;
}

}  // namespace flyloc::render
