#include "codec/baseline/draco_codec.h"

#include <chrono>

#include "draco/compression/decode.h"
#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"

namespace nmsh {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One position attribute with identity point -> value mapping: Draco's own builders
// would deduplicate or split vertices, which changes what is being compared.
std::unique_ptr<draco::Mesh> to_draco(const Mesh& m) {
  auto d = std::make_unique<draco::Mesh>();
  const uint32_t n = static_cast<uint32_t>(m.positions.size());
  d->set_num_points(n);
  draco::GeometryAttribute ga;
  ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
  const int id = d->AddAttribute(ga, true, n);
  draco::PointAttribute* pos = d->attribute(id);
  for (uint32_t i = 0; i < n; ++i) {
    const float p[3] = {static_cast<float>(m.positions[i].x), static_cast<float>(m.positions[i].y),
                        static_cast<float>(m.positions[i].z)};
    pos->SetAttributeValue(draco::AttributeValueIndex(i), p);
  }
  d->SetNumFaces(m.triangles.size());
  for (size_t f = 0; f < m.triangles.size(); ++f) {
    const Tri& t = m.triangles[f];
    d->SetFace(draco::FaceIndex(static_cast<uint32_t>(f)),
               {draco::PointIndex(t[0]), draco::PointIndex(t[1]), draco::PointIndex(t[2])});
  }
  return d;
}

}  // namespace

bool draco_encode(const Mesh& mesh, const DracoSettings& s, std::vector<uint8_t>* out, double* seconds,
                  std::string* error) {
  if (s.quantization_bits < 1 || s.quantization_bits > 30) {
    *error = "draco: quantization bits must be 1..30, got " + std::to_string(s.quantization_bits);
    return false;
  }
  if (s.compression_level < 0 || s.compression_level > 10) {
    *error = "draco: compression level must be 0..10, got " + std::to_string(s.compression_level);
    return false;
  }
  if (mesh.positions.empty() || mesh.triangles.empty()) {
    *error = "draco: empty mesh";
    return false;
  }
  const std::unique_ptr<draco::Mesh> d = to_draco(mesh);
  draco::Encoder enc;
  enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, s.quantization_bits);
  const int speed = 10 - s.compression_level;
  enc.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer buf;
  const auto t0 = std::chrono::steady_clock::now();
  const draco::Status st = enc.EncodeMeshToBuffer(*d, &buf);
  if (seconds) *seconds = seconds_since(t0);
  if (!st.ok()) {
    *error = std::string("draco: encode failed: ") + st.error_msg();
    return false;
  }
  out->assign(reinterpret_cast<const uint8_t*>(buf.data()), reinterpret_cast<const uint8_t*>(buf.data()) + buf.size());
  return true;
}

bool draco_decode(const uint8_t* data, size_t size, Mesh* out, double* seconds, std::string* error) {
  const auto t0 = std::chrono::steady_clock::now();
  draco::DecoderBuffer buf;
  buf.Init(reinterpret_cast<const char*>(data), size);
  draco::Decoder dec;
  auto res = dec.DecodeMeshFromBuffer(&buf);
  if (!res.ok()) {
    *error = std::string("draco: decode failed: ") + res.status().error_msg();
    return false;
  }
  const std::unique_ptr<draco::Mesh> d = std::move(res).value();
  const draco::PointAttribute* pos = d->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (!pos || pos->num_components() != 3) {
    *error = "draco: decoded mesh has no 3-component position attribute";
    return false;
  }
  const uint32_t n = d->num_points();
  out->positions.resize(n);
  out->triangles.resize(d->num_faces());
  float p[3];
  for (uint32_t i = 0; i < n; ++i) {
    // ConvertValue handles any stored data type (the decoder returns float32 here).
    if (!pos->ConvertValue<float>(pos->mapped_index(draco::PointIndex(i)), 3, p)) {
      *error = "draco: cannot read decoded position " + std::to_string(i);
      return false;
    }
    out->positions[i] = Vec3{p[0], p[1], p[2]};
  }
  for (uint32_t f = 0; f < d->num_faces(); ++f) {
    const draco::Mesh::Face& face = d->face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = face[k].value();
      if (v >= n) {
        *error = "draco: decoded face " + std::to_string(f) + " has an out-of-range vertex";
        return false;
      }
      out->triangles[f][k] = v;
    }
  }
  if (seconds) *seconds = seconds_since(t0);
  return true;
}

}  // namespace nmsh
