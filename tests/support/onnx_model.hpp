#pragma once
// Tiny ONNX models written byte by byte (protobuf wire format), for the DNN detector's error
// paths: no model can be downloaded here, and the onnx Python package is not a dependency.
// Field numbers are those of onnx.proto (ModelProto, GraphProto, NodeProto, ValueInfoProto,
// TypeProto, TensorShapeProto, TensorProto, OperatorSetIdProto).
#include <cstdint>
#include <string>
#include <vector>

namespace flyloc::test {

namespace onnx_detail {
inline void varint(std::string& out, std::uint64_t v) {
  while (v >= 0x80) {
    out += static_cast<char>((v & 0x7f) | 0x80);
    v >>= 7;
  }
  out += static_cast<char>(v);
}
inline void key(std::string& out, int field, int wire) { varint(out, (static_cast<std::uint64_t>(field) << 3) | wire); }
inline void int_field(std::string& out, int field, std::int64_t v) {
  key(out, field, 0);
  varint(out, static_cast<std::uint64_t>(v));
}
inline void bytes_field(std::string& out, int field, const std::string& bytes) {
  key(out, field, 2);
  varint(out, bytes.size());
  out += bytes;
}
// ValueInfoProto of a float tensor with a fixed shape.
inline std::string value_info(const std::string& name, const std::vector<std::int64_t>& shape) {
  std::string dims;
  for (auto d : shape) {
    std::string dim;
    int_field(dim, 1, d);  // Dimension.dim_value
    bytes_field(dims, 1, dim);
  }
  std::string tensor;
  int_field(tensor, 1, 1);  // elem_type FLOAT
  bytes_field(tensor, 2, dims);
  std::string type;
  bytes_field(type, 1, tensor);  // TypeProto.tensor_type
  std::string vi;
  bytes_field(vi, 1, name);
  bytes_field(vi, 2, type);
  return vi;
}
}  // namespace onnx_detail

struct OnnxNode {
  std::string op_type;
  std::vector<std::string> inputs, outputs;
};
struct OnnxInt64Initializer {
  std::string name;
  std::vector<std::int64_t> values;  // a 1-D INT64 tensor (e.g. a Reshape target shape)
};

/// A model with one float input "images" of `input_shape`, the nodes, and one float output.
inline std::string onnx_model(const std::vector<std::int64_t>& input_shape, const std::vector<OnnxNode>& nodes,
                              const std::string& output, const std::vector<std::int64_t>& output_shape,
                              const std::vector<OnnxInt64Initializer>& initializers = {}) {
  using namespace onnx_detail;
  std::string graph;
  for (const auto& n : nodes) {
    std::string node;
    for (const auto& i : n.inputs) bytes_field(node, 1, i);
    for (const auto& o : n.outputs) bytes_field(node, 2, o);
    bytes_field(node, 4, n.op_type);
    bytes_field(graph, 1, node);
  }
  bytes_field(graph, 2, "flyloc-test");
  for (const auto& init : initializers) {
    std::string t;
    int_field(t, 1, static_cast<std::int64_t>(init.values.size()));  // dims
    int_field(t, 2, 7);                                                // data_type INT64
    for (auto v : init.values) int_field(t, 7, v);                     // int64_data
    bytes_field(t, 8, init.name);
    bytes_field(graph, 5, t);
  }
  bytes_field(graph, 11, value_info("images", input_shape));
  bytes_field(graph, 12, value_info(output, output_shape));
  std::string model;
  int_field(model, 1, 7);  // ir_version
  bytes_field(model, 2, "flyloc-test");
  std::string opset;
  bytes_field(opset, 1, "");
  int_field(opset, 2, 13);
  bytes_field(model, 8, opset);
  bytes_field(model, 7, graph);
  return model;
}

}  // namespace flyloc::test
