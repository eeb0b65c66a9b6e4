// Builds the long-video fixture of benchmarks/video_memory.sh: a rendered hover run (flyloc render
// --format jpg: frames/, telemetry.csv, true_boxes.txt) repeated R times as one Motion-JPEG video
// with telemetry and MOT boxes renumbered to match. The camera hovers, so the repeats join without
// a jump. Not a product tool: it trusts its input (the render's own output).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace fs = std::filesystem;

namespace {

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// "frame,rest" -> rest (the part after the first comma).
std::string after_first_field(const std::string& line) { return line.substr(line.find(',') + 1); }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::cerr << "usage: " << argv[0] << " RENDER_DIR REPEATS FPS OUT_DIR\n";
    return 2;
  }
  const fs::path in = argv[1], out = argv[4];
  const int repeats = std::stoi(argv[2]);
  const double fps = std::stod(argv[3]);
  fs::create_directories(out);

  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(in / "frames")) frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  const auto telemetry = lines_of(in / "telemetry.csv");
  const auto boxes = lines_of(in / "true_boxes.txt");
  const int n = static_cast<int>(frames.size());
  if (n == 0 || static_cast<int>(telemetry.size()) != n + 1) {
    std::cerr << "expected one telemetry row per frame in " << in << "\n";
    return 2;
  }

  // Telemetry: frame and time_s renumbered; the pose columns of the source row.
  std::ofstream tel(out / "telemetry.csv");
  tel << telemetry[0] << "\n";
  std::ofstream mot(out / "boxes.txt");
  for (int r = 0; r < repeats; ++r) {
    for (int i = 0; i < n; ++i) {
      const int frame = r * n + i + 1;
      const std::string rest = after_first_field(after_first_field(telemetry[i + 1]));
      char time[32];
      std::snprintf(time, sizeof time, "%.6f", (frame - 1) / fps);
      tel << frame << "," << time << "," << rest << "\n";
    }
    for (const auto& b : boxes) {
      if (b.empty()) continue;
      mot << r * n + std::stoi(b.substr(0, b.find(','))) << "," << after_first_field(b) << "\n";
    }
  }

  const cv::Mat first = cv::imread(frames[0].string());
  cv::VideoWriter video((out / "video.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                        first.size());
  if (!video.isOpened()) {
    std::cerr << "cannot write " << out / "video.avi" << "\n";
    return 1;
  }
  for (int r = 0; r < repeats; ++r) {
    for (const auto& f : frames) video.write(cv::imread(f.string()));
  }
  fs::copy_file(in / "camera.yaml", out / "camera.yaml", fs::copy_options::overwrite_existing);
  return 0;
}
