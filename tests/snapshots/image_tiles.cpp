// The pixels of PNG images as tiles, for snapshot.py: prints one JSON object
// per image with its size and, per 64 x 64 tile, an FNV-1a hash of its BGR
// bytes and its mean colour, so that a changed pixel shows as the tile that
// holds it, with the colour it had and has. FNV-1a (Fowler, Noll, Vo) is 12
// lines; no library here hashes bytes without pulling in a crypto stack.
#include <opencv2/imgcodecs.hpp>

#include <cstdint>
#include <cstdio>
#include <string>

namespace {

constexpr int kTile = 64;

std::uint32_t fnv1a(const cv::Mat &tile) {
  std::uint32_t h = 2166136261u;
  for (int y = 0; y < tile.rows; ++y) {
    const auto *row = tile.ptr<std::uint8_t>(y);
    for (int i = 0; i < tile.cols * 3; ++i)
      h = (h ^ row[i]) * 16777619u;
  }
  return h;
}

} // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: image_tiles IMAGE.png ...\n");
    return 2;
  }
  for (int a = 1; a < argc; ++a) {
    const cv::Mat image = cv::imread(argv[a], cv::IMREAD_COLOR);
    if (image.empty()) {
      std::fprintf(stderr, "image_tiles: cannot read '%s' as an image\n", argv[a]);
      return 1;
    }
    std::printf("{\"width\":%d,\"height\":%d,\"tiles\":{", image.cols, image.rows);
    bool first = true;
    for (int y0 = 0; y0 < image.rows; y0 += kTile)
      for (int x0 = 0; x0 < image.cols; x0 += kTile) {
        const cv::Rect box(x0, y0, std::min(kTile, image.cols - x0),
                           std::min(kTile, image.rows - y0));
        const cv::Mat tile = image(box);
        const cv::Scalar mean = cv::mean(tile);
        std::printf("%s\"x %d-%d y %d-%d\":\"%08x, mean BGR %.2f %.2f %.2f\"", first ? "" : ",", x0,
                    x0 + box.width - 1, y0, y0 + box.height - 1, fnv1a(tile), mean[0], mean[1],
                    mean[2]);
        first = false;
      }
    std::printf("}}\n");
  }
  return 0;
}
