// Writes the fuzz targets' seed corpora (tests/fuzz/corpus/<target>/): small, valid inputs of
// every variant each reader knows, made by Relume's own writers where it has them and by the
// format's library otherwise. Small on purpose: libFuzzer mutates a 200-byte file far faster
// than a 200-kB one, and each variant reaches another branch of the reader.
//   relume_fuzz_seeds OUT_FOLDER [SAMPLE_PROJECT]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfTiledOutputFile.h>
#include <opencv2/imgcodecs.hpp>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/radiometry/radiometry_cache.h"
#include "reconstruct/scene/project.h"
#include "reconstruct/scene/synthetic_room.h"
#include "support/project_examples.h"
#include "support/radiometry_rooms.h"

namespace fs = std::filesystem;
using namespace relume;

namespace {

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// A small image with a gradient and one bright pixel (a "lamp").
Image smallImage(int width, int height) {
  Image image(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at(x, y) = glm::vec3(0.1f + 0.05f * x, 0.2f + 0.1f * y, 0.3f);
    }
  }
  image.at(width / 2, 0) = glm::vec3(40.0f, 35.0f, 30.0f);
  return image;
}

void check(const Status& s) {
  if (!s) throw std::runtime_error(s.message());
}

// OpenEXR variants: each compression, half and float, RGB, RGBA, luminance only, tiled.
void exrSeeds(const fs::path& dir) {
  const Image image = smallImage(8, 4);
  check(writeExr(dir / "float-rgb-zip.exr", image));
  ScalarImage alpha(8, 4, 1.0f);
  check(writeExr(dir / "half-rgba-zip.exr", image, &alpha, ExrPixelType::kHalf));
  const std::vector<std::pair<const char*, Imf::Compression>> compressions = {
      {"none", Imf::NO_COMPRESSION},     {"rle", Imf::RLE_COMPRESSION},
      {"zips", Imf::ZIPS_COMPRESSION},   {"piz", Imf::PIZ_COMPRESSION},
      {"pxr24", Imf::PXR24_COMPRESSION}, {"b44", Imf::B44_COMPRESSION},
      {"dwaa", Imf::DWAA_COMPRESSION}};
  std::vector<half> r, g, b;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      r.push_back(half(image.at(x, y).r));
      g.push_back(half(image.at(x, y).g));
      b.push_back(half(image.at(x, y).b));
    }
  }
  const auto frame = [&](Imf::FrameBuffer* fb, bool rgb) {
    const size_t xs = sizeof(half), ys = sizeof(half) * 8;
    if (rgb) {
      fb->insert("R", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(r.data()), xs, ys));
      fb->insert("G", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(g.data()), xs, ys));
      fb->insert("B", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(b.data()), xs, ys));
    } else {
      fb->insert("Y", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(g.data()), xs, ys));
    }
  };
  for (const auto& [name, compression] : compressions) {
    Imf::Header header(8, 4);
    header.compression() = compression;
    for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::HALF));
    Imf::OutputFile out((dir / (std::string("half-rgb-") + name + ".exr")).c_str(), header);
    Imf::FrameBuffer fb;
    frame(&fb, true);
    out.setFrameBuffer(fb);
    out.writePixels(4);
  }
  {
    Imf::Header header(8, 4);
    header.channels().insert("Y", Imf::Channel(Imf::HALF));
    Imf::OutputFile out((dir / "half-y.exr").c_str(), header);
    Imf::FrameBuffer fb;
    frame(&fb, false);
    out.setFrameBuffer(fb);
    out.writePixels(4);
  }
  {
    Imf::Header header(8, 4);
    header.setTileDescription(Imf::TileDescription(4, 4));
    for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::HALF));
    Imf::TiledOutputFile out((dir / "half-rgb-tiled.exr").c_str(), header);
    Imf::FrameBuffer fb;
    frame(&fb, true);
    out.setFrameBuffer(fb);
    out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
  }
}

void radianceSeeds(const fs::path& dir) {
  check(writeRadianceHdr(dir / "rle.hdr", smallImage(16, 4)));  // RLE needs 8..32767 wide
  check(writeRadianceHdr(dir / "flat.hdr", smallImage(4, 2)));
  // A flat file by hand, with the other magic, an exposure line and a flipped orientation.
  std::string flat = "#?RGBE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n+Y 2 +X 2\n";
  for (const unsigned char c : {128, 64, 32, 129, 200, 100, 50, 128, 1, 2, 3, 136, 9, 9, 9, 120}) {
    flat.push_back(static_cast<char>(c));
  }
  writeText(dir / "rgbe-flipped.hdr", flat);
}

void pfmSeeds(const fs::path& dir) {
  check(writePfm(dir / "colour-little.pfm", smallImage(4, 2)));
  // Grey, big-endian (a positive scale).
  std::string grey = "Pf\n2 2\n1.0\n";
  for (const float f : {0.25f, 0.5f, 1.0f, 8.0f}) {
    const auto bits = std::bit_cast<uint32_t>(f);
    for (int k = 3; k >= 0; --k) grey.push_back(static_cast<char>((bits >> (8 * k)) & 0xff));
  }
  writeText(dir / "grey-big.pfm", grey);
}

void ldrSeeds(const fs::path& dir) {
  check(writePng(dir / "srgb.png", smallImage(8, 4)));
  cv::Mat rgb8(4, 8, CV_8UC3), grey16(4, 8, CV_16UC1), rgba8(4, 8, CV_8UC4);
  cv::randu(rgb8, 0, 255);
  cv::randu(grey16, 0, 65535);
  cv::randu(rgba8, 0, 255);
  cv::imwrite((dir / "grey16.png").string(), grey16);
  cv::imwrite((dir / "rgba.png").string(), rgba8);
  cv::imwrite((dir / "photo.jpg").string(), rgb8, {cv::IMWRITE_JPEG_QUALITY, 80});
  cv::imwrite((dir / "progressive.jpg").string(), rgb8, {cv::IMWRITE_JPEG_PROGRESSIVE, 1});
}

void objSeeds(const fs::path& dir) {
  // The corner cupboard of issue 9 is in regressions/obj/, which the fuzz runs also start from.
  writeText(dir / "triangles-groups.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0.5\nvn 0 0 1\nvt 0 0\ng a\nf 1/1/1 2/1/1 3/1/1\n"
            "g b\nf -3 -1 -2\n");
  // A non-convex L-shaped polygon (ear clipping) and a non-planar quad (triangulated).
  writeText(dir / "polygons.obj",
            "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nv 0 0 1\nv 1 0 1.2\n"
            "f 1 2 3 4 5 6\nf 1 2 8 7\n");
}

void plySeeds(const fs::path& dir) {
  const std::string header_common =
      "element vertex 4\nproperty double x\nproperty double y\nproperty double z\n"
      "element face 2\nproperty list uchar int vertex_indices\nproperty int material\n"
      "property int primitive\nend_header\n";
  writeText(dir / "ascii.ply",
            "ply\nformat ascii 1.0\ncomment material 0 floor\ncomment material 1 wall\n" +
                header_common + "0 0 0\n1 0 0\n1 1 0\n0 1 1\n3 0 1 2 0 -1\n3 0 2 3 1 4\n");
  std::string binary = "ply\nformat binary_little_endian 1.0\n" + header_common;
  const auto put = [&binary](const auto value) {
    const char* bytes = reinterpret_cast<const char*>(&value);
    binary.append(bytes, sizeof value);
  };
  for (const double p : {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0}) put(p);
  for (const int f : {0, 2}) {
    put(static_cast<unsigned char>(3));
    for (const int v : {0, 1 + f / 2, 2 + f / 2}) put(v);
    put(f / 2);
    put(-1);
  }
  writeText(dir / "binary.ply", binary);
  writeText(dir / "float-uint.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uint8 uint32 vertex_index\n"
            "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
}

// Objects (importObjectMesh): an OBJ with texture coordinates, normals, quads and a degenerate
// face (and an MTL that is not there), and PLYs with face colours (ascii) and with vertex
// colours, normals and uvs (binary). Odd and even lengths both occur, so both units and up axes
// run.
void objectSeeds(const fs::path& dir) {
  writeText(dir / "quads-uv-normals.obj",
            "mtllib none.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\n"
            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 -1\nusemtl wood\n"
            "f 1/1/1 4/4/1 3/3/1 2/2/1\nf 1/1 2/2 6/3 5/4\nf 2 3 6\nf 1 1 2\n");
  writeText(dir / "face-colours.ply",
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nelement face 4\nproperty list uchar int vertex_indices\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
            "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1 255 0 0\n3 0 1 3 0 255 0\n3 1 2 3 0 0 255\n"
            "3 0 3 2 9 9 9\n");
  std::string binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty float s\nproperty float t\nproperty uchar red\n"
      "property uchar green\nproperty uchar blue\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  const auto put = [&binary](const auto value) {
    const char* bytes = reinterpret_cast<const char*>(&value);
    binary.append(bytes, sizeof value);
  };
  for (const int i : {0, 1, 2}) {
    const float x = i == 1 ? 1.0f : 0.0f, y = i == 2 ? 1.0f : 0.0f;
    for (const float f : {x, y, 0.0f, 0.0f, 0.0f, 1.0f, x, y}) put(f);
    for (const unsigned char c : {200, 100, 50}) put(c);
  }
  put(static_cast<unsigned char>(3));
  for (const int v : {0, 1, 2}) put(v);
  writeText(dir / "vertex-colours-normals.ply", binary);
}

// An estimate of the small lamp box room, as the window and `relume estimate` cache it.
void cacheSeeds(const fs::path& dir) {
  const RoomMesh room = test::lampBoxRoom();
  EnvironmentMap map;
  map.radiance = Image(16, 8, glm::vec3(0.4f, 0.35f, 0.3f));
  map.confidence = ScalarImage(16, 8, 1.0f);
  for (int x = 10; x < 12; ++x) map.radiance.at(x, 0) = glm::vec3(30.0f);
  ProbePose pose;
  pose.centre_in_world = glm::dvec3(0.9, 0.8, 1.1);
  RadiometryOptions o;
  o.patches.max_area_m2 = 4.0;
  o.patches.max_refine_levels = 0;
  o.form_factors.rays_per_patch = 8;
  o.compute_volume = true;
  o.volume.resolution_x = o.volume.resolution_y = o.volume.resolution_z = 2;
  o.volume.rays_per_point = 8;
  const glm::dvec3 lo(0.0), hi(2.0);
  Expected<Radiometry> r = estimateRadiometry(room, map, pose, lo, hi, o);
  if (!r) throw std::runtime_error(r.error().message);
  check(saveRadiometryCache(*r, radiometryInputKey(room, map, pose, lo, hi, o),
                            dir / "lamp-box.bin"));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: relume_fuzz_seeds OUT_FOLDER [SAMPLE_PROJECT]\n");
    return 2;
  }
  const fs::path out = argv[1];
  try {
    const auto folder = [&out](const char* name) {
      fs::create_directories(out / name);
      return out / name;
    };
    exrSeeds(folder("exr"));
    radianceSeeds(folder("radiance_hdr"));
    pfmSeeds(folder("pfm"));
    ldrSeeds(folder("ldr"));
    objSeeds(folder("obj"));
    plySeeds(folder("ply"));
    objectSeeds(folder("object"));
    cacheSeeds(folder("cache"));
    // A synthetic room with its picks (fast to solve, every primitive kind) beside the sample.
    Project synthetic = synthetic::syntheticProject({});
    if (synthetic.probe.path.empty()) synthetic.probe.path = out / "probe.exr";
    for (const char* target : {"project", "project_solve"}) {
      check(saveProject(synthetic, folder(target) / "synthetic-room.relume.json"));
    }
    // The same room with an augmentation (format 3): a file object, a sphere and a box.
    Project augmented = synthetic;
    augmented.augmentation = test::exampleAugmentation(folder("project"));
    check(saveProject(augmented, folder("project") / "augmented-room.relume.json"));
    if (argc > 2) {
      for (const char* target : {"project", "project_solve"}) {
        fs::copy_file(argv[2], folder(target) / "hotel-room.relume.json",
                      fs::copy_options::overwrite_existing);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "relume_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  std::printf("seeds written under %s\n", out.c_str());
  return 0;
}
