// tests/cpu/reference_data.cpp: the mapping of sh-reference.json onto ShReference. The JSON itself is read by
// src/core/json.h, the parser the program uses; shape problems throw, as a test helper should.
#include "reference_data.h"

#include <stdexcept>

#include "core/file_io.h"
#include "core/json.h"

namespace vkprt::test {
namespace {

using json::Value;

// Shape checks: each names the field, so a changed file says what changed.
const Value& field(const Value& obj, const std::string& key) {
    const Value* v = obj.find(key);
    if (!v) throw std::runtime_error("sh-reference.json: missing field \"" + key + "\"");
    return *v;
}

const std::vector<Value>& itemsOf(const Value& array, const char* what) {
    if (!array.isArray()) throw std::runtime_error(std::string("sh-reference.json: ") + what + " is not a list");
    return array.array();
}

std::vector<double> numbers(const Value& array, const char* what) {
    std::vector<double> out;
    for (const Value& item : itemsOf(array, what)) {
        if (!item.isNumber()) throw std::runtime_error(std::string("sh-reference.json: ") + what);
        out.push_back(item.number());
    }
    return out;
}

glm::dvec3 vec3Of(const Value& array, const char* what) {
    std::vector<double> v = numbers(array, what);
    if (v.size() != 3) throw std::runtime_error(std::string("sh-reference.json: ") + what + " is not 3 numbers");
    return {v[0], v[1], v[2]};
}

// A list of rows of numbers, flattened row by row.
std::vector<double> rowsOf(const Value& rows, size_t rowLength, const char* what) {
    std::vector<double> out;
    for (const Value& row : itemsOf(rows, what)) {
        std::vector<double> r = numbers(row, what);
        if (r.size() != rowLength) throw std::runtime_error(std::string("sh-reference.json: ") + what + " row size");
        out.insert(out.end(), r.begin(), r.end());
    }
    return out;
}

ShReference::Rotation rotationOf(const Value& entry, size_t coeffs) {
    ShReference::Rotation rot;
    std::vector<double> r = rowsOf(field(entry, "matrix"), 3, "rotation matrix");
    if (r.size() != 9) throw std::runtime_error("sh-reference.json: rotation matrix is not 3x3");
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) rot.matrix[col][row] = r[row * 3 + col]; // file rows -> glm columns
    rot.sh = rowsOf(field(entry, "sh_matrix"), coeffs, "sh_matrix");
    if (rot.sh.size() != coeffs * coeffs) throw std::runtime_error("sh-reference.json: sh_matrix is not square");
    return rot;
}

std::string joinedText(const Value& v, const char* what) { // a string, or a list of strings joined by spaces
    if (v.isString()) return v.string();
    std::string out;
    for (const Value& item : itemsOf(v, what)) {
        if (!item.isString()) throw std::runtime_error(std::string("sh-reference.json: ") + what + " is not text");
        out += (out.empty() ? "" : " ") + item.string();
    }
    return out;
}

} // namespace

ShReference loadShReference() {
    const std::string path = PRT_SOURCE_DIR "/tests/data/sh-reference.json";
    Result<std::vector<uint8_t>> bytes = readFileBytes(path);
    if (!bytes) throw std::runtime_error(bytes.error().message + " (it is committed under tests/data/)");
    Result<Value> parsed = json::parse(std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()));
    if (!parsed) throw std::runtime_error(path + ": " + parsed.error().message);
    const Value& root = parsed.value();

    ShReference ref;
    const Value& bands = field(root, "bands");
    if (!bands.isNumber()) throw std::runtime_error("sh-reference.json: bands is not a number");
    ref.bands = int(bands.number());
    const size_t coeffs = size_t(ref.bands) * ref.bands;
    for (const Value& d : itemsOf(field(root, "directions"), "directions"))
        ref.directions.push_back(vec3Of(d, "directions"));
    for (const Value& v : itemsOf(field(root, "values"), "values")) {
        ref.values.push_back(numbers(v, "values"));
        if (ref.values.back().size() != coeffs) throw std::runtime_error("sh-reference.json: values row size");
    }
    for (const Value& r : itemsOf(field(root, "rotations"), "rotations")) ref.rotations.push_back(rotationOf(r, coeffs));
    for (const Value& t : itemsOf(field(root, "unoccluded_transfer"), "unoccluded_transfer"))
        ref.unoccludedTransfer.emplace_back(vec3Of(field(t, "normal"), "normal"),
                                            numbers(field(t, "transfer"), "transfer"));
    ref.rotationRule = joinedText(field(root, "rotation_rule"), "rotation_rule");
    ref.unoccludedTransferRule = joinedText(field(root, "unoccluded_transfer_rule"), "unoccluded_transfer_rule");
    ref.generatedBy = joinedText(field(root, "generated_by"), "generated_by");
    return ref;
}

} // namespace vkprt::test
