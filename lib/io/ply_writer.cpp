// PLY for triangle meshes: binary little-endian (what most tools read fastest)
// or ascii; vertex normals and colours, face colours.
#include "io/output_file.hpp"
#include "tsubu/io/exporter.hpp"

namespace tsubu {

void write_ply(const std::string& path, const PolygonObject& m, WriteEncoding encoding) {
  if (auto e = m.validate())
    throw Error(ErrorKind::InvalidObject, "cannot write an invalid mesh: " + e->message());
  const bool ascii = encoding == WriteEncoding::Ascii;
  const bool vn = m.normal_binding == NormalBinding::Vertex;
  const bool vc = m.color_binding == ColorBinding::Vertex;
  const bool fc = m.color_binding == ColorBinding::Primitive;
  io::OutputFile f(path);
  std::string h = std::string("ply\nformat ") + (ascii ? "ascii" : "binary_little_endian") +
                  " 1.0\ncomment written by tsubu\nelement vertex " +
                  std::to_string(m.positions.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\n";
  if (vn) h += "property float nx\nproperty float ny\nproperty float nz\n";
  if (vc) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  h += "element face " + std::to_string(m.triangles.size()) +
       "\nproperty list uchar int vertex_indices\n";
  if (fc) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  h += "end_header\n";
  f.text(h);
  if (!ascii && !vn && !vc && !fc) {
    // The common case in one pass per array, without per-value calls.
    f.put_array(reinterpret_cast<const float*>(m.positions.data()), m.positions.size() * 3, false);
    std::vector<unsigned char> rec(13 * 4096);
    for (std::size_t t = 0; t < m.triangles.size(); t += 4096) {
      const std::size_t k = std::min<std::size_t>(4096, m.triangles.size() - t);
      for (std::size_t i = 0; i < k; ++i) {
        rec[13 * i] = 3;
        std::memcpy(&rec[13 * i + 1], &m.triangles[t + i], 12);
        if (std::endian::native == std::endian::big)
          for (int c = 0; c < 3; ++c)
            std::reverse(&rec[13 * i + 1 + 4 * c], &rec[13 * i + 5 + 4 * c]);
      }
      f.write(rec.data(), 13 * k);
    }
    f.commit();
    return;
  }
  std::string line;
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    line.clear();
    for (int a = 0; a < 3; ++a) {
      if (ascii)
        line += io::format_number(m.positions[v][a]) + " ";
      else
        f.put(m.positions[v][a], false);
    }
    if (vn)
      for (int a = 0; a < 3; ++a) {
        if (ascii)
          line += io::format_number(m.normals[v][a]) + " ";
        else
          f.put(m.normals[v][a], false);
      }
    if (vc)
      for (int a = 0; a < 3; ++a) {
        if (ascii)
          line += std::to_string(int(m.colors[v][a])) + " ";
        else
          f.put(m.colors[v][a], false);
      }
    if (ascii) {
      line.back() = '\n';
      f.text(line);
    }
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    if (ascii) {
      line = "3";
      for (int c = 0; c < 3; ++c) line += " " + std::to_string(m.triangles[t][c]);
      if (fc)
        for (int c = 0; c < 3; ++c) line += " " + std::to_string(int(m.colors[t][c]));
      f.text(line + "\n");
      continue;
    }
    f.put(std::uint8_t(3), false);
    for (int c = 0; c < 3; ++c) f.put(std::int32_t(m.triangles[t][c]), false);
    if (fc)
      for (int c = 0; c < 3; ++c) f.put(m.colors[t][c], false);
  }
  f.commit();
}

}  // namespace tsubu
