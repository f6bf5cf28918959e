// tests/cpu/npy_test.cpp: the .npy writer and reader: the exact bytes of the header (magic, version, 64-byte
// alignment, dict text), round trips, version 2.0 input and one-line errors for bad files; numpy itself reads
// the output (without numpy that test fails, or skips under PRT_ALLOW_SKIP=1: tests/skip_rule.h).
#include <gtest/gtest.h>

#include "skip_rule.h"
#include "temp_dir_test.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "core/npy.h"

namespace vkprt {
namespace {

namespace fs = std::filesystem;

std::string readAll(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeAll(const std::string& path, const std::string& bytes) {
    std::error_code ec;
    fs::remove(path, ec); // a new file, not a truncated one: ext4 flushes files truncated and rewritten
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

std::vector<float> pattern(size_t count) {
    std::vector<float> v(count);
    for (size_t i = 0; i < count; ++i) v[i] = (i % 3 == 0 ? -1.0f : 1.0f) * (0.125f + 0.37f * float(i));
    return v;
}

// A .npy file with the given header dict, padded to 64 bytes, and data bytes.
std::string npyFile(const std::string& dict, const std::string& data, int major = 1) {
    const size_t prefix = major == 1 ? 10 : 12;
    std::string header = dict;
    header.append((64 - (prefix + header.size() + 1) % 64) % 64, ' ');
    header += '\n';
    std::string file = "\x93NUMPY";
    file += char(major);
    file += '\0';
    for (size_t i = 0; i < prefix - 8; ++i) file += char((header.size() >> (8 * i)) & 0xff);
    return file + header + data;
}

std::string floatBytes(const std::vector<float>& v) {
    return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
}

class NpyTest : public test::TempDirTest {
protected:
    void expectRejected(const std::string& name, const std::string& bytes, const std::string& why) {
        writeAll(path(name), bytes);
        Result<NpyArray> read = readNpyFloat32(path(name));
        ASSERT_FALSE(read.ok()) << why;
        const std::string& message = read.error().message;
        EXPECT_EQ(message.rfind(path(name) + ": ", 0), 0u) << why << ": " << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << why << ": " << message;
    }
};

TEST_F(NpyTest, HeaderIsVersion1AlignedTo64Bytes) {
    struct Case { std::vector<uint64_t> shape; std::string shapeText; };
    const Case cases[] = {{{3, 4}, "(3, 4)"}, {{7}, "(7,)"}, {{}, "()"}, {{2, 3, 5}, "(2, 3, 5)"},
                          {{0, 123456789012}, "(0, 123456789012)"}};
    for (const Case& c : cases) {
        size_t count = 1;
        for (uint64_t n : c.shape) count *= size_t(n);
        std::vector<float> data = pattern(count);
        ASSERT_TRUE(writeNpyFloat32(path("a.npy"), data.data(), c.shape).ok()) << c.shapeText;
        const std::string bytes = readAll(path("a.npy"));
        ASSERT_GE(bytes.size(), 10u);
        EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8)) << c.shapeText;
        const size_t headerBytes = uint8_t(bytes[8]) | size_t(uint8_t(bytes[9])) << 8;
        const size_t dataOffset = 10 + headerBytes;
        EXPECT_EQ(dataOffset % 64, 0u) << c.shapeText;
        ASSERT_EQ(bytes.size(), dataOffset + 4 * count) << c.shapeText;
        const std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': " + c.shapeText + ", }";
        const std::string header = bytes.substr(10, headerBytes);
        EXPECT_EQ(header.substr(0, dict.size()), dict);
        EXPECT_EQ(header.back(), '\n');
        EXPECT_EQ(header.find_first_not_of(' ', dict.size()), headerBytes - 1) << "padding is spaces";
        EXPECT_LT(headerBytes - dict.size(), 64u + 1) << "no more padding than alignment needs";
        EXPECT_EQ(bytes.substr(dataOffset), floatBytes(data)) << c.shapeText;
    }
    EXPECT_EQ(fs::directory_iterator(dir_)->path().filename(), "a.npy"); // no temporary file left
}

TEST_F(NpyTest, RoundTripIsBitExact) {
    std::vector<float> data = pattern(3 * 5);
    data[1] = -0.0f;
    data[2] = std::numeric_limits<float>::denorm_min();
    data[3] = std::numeric_limits<float>::infinity();
    data[4] = std::numeric_limits<float>::quiet_NaN();
    data[5] = std::numeric_limits<float>::max();
    ASSERT_TRUE(writeNpyFloat32(path("r.npy"), data.data(), {3, 5}).ok());
    Result<NpyArray> read = readNpyFloat32(path("r.npy"));
    ASSERT_TRUE(read.ok()) << read.error().message;
    EXPECT_EQ(read->shape, (std::vector<uint64_t>{3, 5}));
    ASSERT_EQ(read->data.size(), data.size());
    for (size_t i = 0; i < data.size(); ++i)
        EXPECT_EQ(std::bit_cast<uint32_t>(read->data[i]), std::bit_cast<uint32_t>(data[i])) << i;
}

TEST_F(NpyTest, ZeroDimensionalAndEmptyArraysRoundTrip) {
    const float one = 2.5f;
    ASSERT_TRUE(writeNpyFloat32(path("scalar.npy"), &one, {}).ok());
    Result<NpyArray> scalar = readNpyFloat32(path("scalar.npy"));
    ASSERT_TRUE(scalar.ok()) << scalar.error().message;
    EXPECT_TRUE(scalar->shape.empty());
    EXPECT_EQ(scalar->data, std::vector<float>{2.5f});

    ASSERT_TRUE(writeNpyFloat32(path("empty.npy"), nullptr, {0, 3}).ok());
    Result<NpyArray> empty = readNpyFloat32(path("empty.npy"));
    ASSERT_TRUE(empty.ok()) << empty.error().message;
    EXPECT_EQ(empty->shape, (std::vector<uint64_t>{0, 3}));
    EXPECT_TRUE(empty->data.empty());
}

TEST_F(NpyTest, WritingUnderARegularFileOrWithoutDataFailsCleanly) {
    std::ofstream(path("blocker")) << "not a folder";
    std::vector<float> data = pattern(4);
    Status status = writeNpyFloat32(path("blocker/out.npy"), data.data(), {4});
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.error().message.rfind(path("blocker/out.npy"), 0), 0u) << status.error().message;
    EXPECT_FALSE(writeNpyFloat32(path("null.npy"), nullptr, {2}).ok());
    EXPECT_FALSE(writeNpyFloat32(path("huge.npy"), data.data(), {1ull << 40, 1ull << 40}).ok());
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"blocker"});
}

TEST_F(NpyTest, ReadsVersion2AndOtherSpellingsOfTheHeader) {
    std::vector<float> data = pattern(6);
    writeAll(path("v2.npy"), npyFile("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", floatBytes(data), 2));
    Result<NpyArray> v2 = readNpyFloat32(path("v2.npy"));
    ASSERT_TRUE(v2.ok()) << v2.error().message;
    EXPECT_EQ(v2->shape, (std::vector<uint64_t>{2, 3}));
    EXPECT_EQ(v2->data, data);

    writeAll(path("order.npy"), npyFile("{\"shape\":(6,),\"fortran_order\":False,\"descr\":\"<f4\"}", floatBytes(data)));
    Result<NpyArray> order = readNpyFloat32(path("order.npy"));
    ASSERT_TRUE(order.ok()) << order.error().message;
    EXPECT_EQ(order->shape, std::vector<uint64_t>{6});
}

TEST_F(NpyTest, BadFilesGiveOneLineErrorsNamingTheFile) {
    const std::string data = floatBytes(pattern(6));
    const std::string good = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }";
    expectRejected("empty.npy", "", "empty file");
    expectRejected("garbage.npy", std::string(300, '\x5a'), "garbage");
    expectRejected("magic.npy", "\x93NUMPX" + npyFile(good, data).substr(6), "wrong magic");
    std::string v3 = npyFile(good, data);
    v3[6] = 3;
    expectRejected("v3.npy", v3, "version 3.0");
    std::string longHeader = npyFile(good, data);
    longHeader[9] = '\x7f';
    expectRejected("hlen.npy", longHeader, "header length past the end");
    expectRejected("f8.npy", npyFile("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }", data), "f8");
    expectRejected("be.npy", npyFile("{'descr': '>f4', 'fortran_order': False, 'shape': (2, 3), }", data), ">f4");
    expectRejected("fortran.npy", npyFile("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }", data), "F");
    expectRejected("nokey.npy", npyFile("{'descr': '<f4', 'shape': (2, 3), }", data), "no fortran_order");
    expectRejected("twice.npy", npyFile("{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (6,)}", data),
                   "repeated key");
    expectRejected("shape.npy", npyFile("{'descr': '<f4', 'fortran_order': False, 'shape': (2, x), }", data), "shape");
    expectRejected("neg.npy", npyFile("{'descr': '<f4', 'fortran_order': False, 'shape': (-6,), }", data), "negative");
    expectRejected("open.npy", npyFile("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3", data), "unclosed");
    expectRejected("tail.npy", npyFile(good + " junk", data), "text after the dict");
    expectRejected("short.npy", npyFile(good, data.substr(1)), "one data byte short");
    expectRejected("long.npy", npyFile(good, data + "x"), "one data byte extra");
    expectRejected("overflow.npy",
                   npyFile("{'descr': '<f4', 'fortran_order': False, 'shape': (4294967296, 4294967296), }", data),
                   "element count overflows");
    const std::string whole = npyFile(good, data);
    for (size_t length = 0; length < whole.size(); ++length)
        expectRejected("cut.npy", whole.substr(0, length), "truncated at " + std::to_string(length));

    Result<NpyArray> missing = readNpyFloat32(path("missing.npy"));
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().message.rfind(path("missing.npy"), 0), 0u);
    Result<NpyArray> folder = readNpyFloat32(dir_.string());
    EXPECT_FALSE(folder.ok());
}

// A Python that imports numpy: python3 on PATH, else Debian's own, which python3-numpy serves when PATH leads to
// another one (pyenv's, a virtual environment's); empty if neither has numpy.
std::string pythonWithNumpy() {
    for (const char* python : {"python3", "/usr/bin/python3"})
        if (std::system((std::string(python) + " -c 'import numpy' >/dev/null 2>&1").c_str()) == 0) return python;
    return {};
}

TEST_F(NpyTest, NumpyReadsTheFile) {
    const std::string python = pythonWithNumpy();
    if (python.empty()) PRT_CANNOT_RUN("numpy is not installed (Debian: python3-numpy; tools/install-deps.sh installs it)");
    std::vector<float> data = pattern(3 * 4);
    ASSERT_TRUE(writeNpyFloat32(path("np.npy"), data.data(), {3, 4}).ok());
    const std::string script = "import numpy as np; a = np.load('" + path("np.npy") +
                               "'); assert a.dtype == np.float32 and a.shape == (3, 4), a; "
                               "assert (a.ravel() == np.array([" + [&] {
                                   std::string list;
                                   char number[32];
                                   for (float f : data) {
                                       std::snprintf(number, sizeof number, "%.9g,", double(f)); // round-trips
                                       list += number;
                                   }
                                   return list;
                               }() + "], dtype=np.float32)).all(), a";
    EXPECT_EQ(std::system((python + " -c \"" + script + "\"").c_str()), 0);
}

} // namespace
} // namespace vkprt
