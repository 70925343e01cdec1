// Google Benchmark of the server's frame decoding (server::DecodeImage), one
// thread, on the frames robots send: a short simulated airlock run (640x480
// PNG files as the simulator writes them: 8-bit gray), or --sequence=DIR.
//
//   BM_DecodeFrame/png          DecodeImage on the PNG files (the 8-bit gray fast
//                               path: lodepng + ISA-L inflate)
//   BM_DecodeFrame/png-opencv   cv::imdecode on the same bytes, the path every
//                               other PNG takes (libpng + zlib)
//   BM_DecodeFrame/jpeg-q95     DecodeImage on the frames re-encoded as JPEG q95
//   BM_DecodeFrame/raw          DecodeImage on raw GRAY8 pixels (a copy)
//
// Usage: bench_image_decode [--frames=N] [--sequence=DIR] [google benchmark flags]
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "bench/frame_bench_flags.h"
#include "client/cli/sequence_messages.h"
#include "core/base/error.h"
#include "core/io/sequence.h"
#include "server/image_decode.h"
#include "sim/run_generator.h"
#include "sim/site.h"

namespace ulysse {
namespace {

int g_frames = 10;
std::string g_sequence;

struct Frames {
  std::vector<v1::Image> png, jpeg, raw;
};
Frames* g_frames_data = nullptr;

void LoadFrames() {
  std::filesystem::path dir = g_sequence;
  std::filesystem::path temp;
  if (g_sequence.empty()) {
    temp = std::filesystem::temp_directory_path() / ("ulysse_bench_decode_" + std::to_string(::getpid()));
    std::filesystem::remove_all(temp);
    const sim::Site site = sim::LoadSite(std::filesystem::path(ULYSSE_DATA_DIR) / "sites" / "airlock");
    sim::RunOptions run;
    run.frames = g_frames;
    run.seed = 3;
    sim::GenerateRun(site, run, temp);
    dir = temp;
  }
  // The images exactly as `ulysse replay` sends them (file bytes, raw GRAY8).
  const Sequence seq = LoadSequence(dir);
  auto frames = std::make_unique<Frames>();
  frames->png = cli::LoadFrameImages(seq, cli::FrameImageMode::kEncoded);
  frames->raw = cli::LoadFrameImages(seq, cli::FrameImageMode::kRawGray8);
  size_t png_bytes = 0;
  for (size_t i = 0; i < frames->raw.size(); ++i) {
    png_bytes += frames->png[i].encoded().size();
    const v1::RawImage& raw = frames->raw[i].raw();
    const cv::Mat gray(raw.height(), raw.width(), CV_8UC1, const_cast<char*>(raw.data().data()));
    std::vector<unsigned char> jpeg_bytes;
    cv::imencode(".jpg", gray, jpeg_bytes, {cv::IMWRITE_JPEG_QUALITY, 95});
    v1::Image jpeg;
    jpeg.set_encoded(std::string(jpeg_bytes.begin(), jpeg_bytes.end()));
    frames->jpeg.push_back(std::move(jpeg));
  }
  if (!temp.empty()) std::filesystem::remove_all(temp);
  if (frames->png.empty()) throw Error(dir.string() + ": no frames");
  std::printf("bench_image_decode: %zu frames %dx%d from %s, PNG %.0f KB a frame\n", frames->png.size(),
              frames->raw[0].raw().width(), frames->raw[0].raw().height(),
              g_sequence.empty() ? "a simulated airlock run" : g_sequence.c_str(),
              png_bytes / 1024.0 / frames->png.size());
  g_frames_data = frames.release();
}

void BM_DecodeFrame(benchmark::State& state, const std::vector<v1::Image>& images) {
  size_t i = 0;
  cv::Mat gray;
  std::string error;
  for (auto _ : state) {
    if (!server::DecodeImage(images[i], {}, 0, 0, &gray, &error)) {
      state.SkipWithError(error.c_str());
      return;
    }
    benchmark::DoNotOptimize(gray.data);
    i = (i + 1) % images.size();
  }
}

void BM_DecodeWithOpenCv(benchmark::State& state) {
  size_t i = 0;
  for (auto _ : state) {
    const std::string& bytes = g_frames_data->png[i].encoded();
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    cv::Mat gray = cv::imdecode(buffer, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) {
      state.SkipWithError("cv::imdecode failed");
      return;
    }
    benchmark::DoNotOptimize(gray.data);
    i = (i + 1) % g_frames_data->png.size();
  }
}

}  // namespace
}  // namespace ulysse

int main(int argc, char** argv) {
  ulysse::FrameBenchFlags flags;
  flags.frames = ulysse::g_frames;
  if (!ulysse::InitFrameBench(argc, argv, 1, &flags)) return 1;
  ulysse::g_frames = flags.frames;
  ulysse::g_sequence = flags.sequence;
  try {
    ulysse::LoadFrames();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_image_decode: %s\n", e.what());
    return 1;
  }
  const ulysse::Frames& f = *ulysse::g_frames_data;
  benchmark::RegisterBenchmark("BM_DecodeFrame/png", ulysse::BM_DecodeFrame, f.png)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_DecodeFrame/png-opencv", ulysse::BM_DecodeWithOpenCv)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_DecodeFrame/jpeg-q95", ulysse::BM_DecodeFrame, f.jpeg)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_DecodeFrame/raw", ulysse::BM_DecodeFrame, f.raw)->Unit(benchmark::kMillisecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
