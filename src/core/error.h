// src/core/error.h: errors the user can fix (bad files, bad arguments, missing devices), returned as values.
// Bugs use PRT_ASSERT and failed Vulkan calls throw VulkanError (src/core/check.h); this file is for the rest.
#pragma once

#include <cstdlib>
#include <string>
#include <utility>
#include <variant>

namespace vkprt {

// One plain sentence that names the file or argument and the problem, e.g.
// "scenes/x.gltf: file not found". Printed on one line as "vkprt: <message>".
struct Error {
    std::string message;
};

// A value or an Error; the small stand-in for C++23's std::expected.
template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : v_(std::move(value)) {}
    Result(Error error) : v_(std::move(error)) {}

    bool ok() const { return v_.index() == 0; }
    explicit operator bool() const { return ok(); }

    T& value() & { return std::get<0>(v_); }
    const T& value() const& { return std::get<0>(v_); }
    T&& value() && { return std::get<0>(std::move(v_)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }

    const Error& error() const { return std::get<1>(v_); }

private:
    std::variant<T, Error> v_;
};

// Result<void>: success or an Error.
struct Status {
    Status() = default;
    Status(Error error) : error_(std::move(error)), failed_(true) {}
    bool ok() const { return !failed_; }
    explicit operator bool() const { return ok(); }
    const Error& error() const { return error_; }

private:
    Error error_;
    bool failed_ = false;
};

// Builds an Error whose message starts with the file name: "path: what".
inline Error fileError(const std::string& path, const std::string& what) {
    return Error{path + ": " + what};
}

} // namespace vkprt
