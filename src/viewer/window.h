// src/viewer/window.h: a GLFW window with a Vulkan surface, and the input it received since the last poll.
//  - Window::create fails with a one-line error when there is no display (no DISPLAY or WAYLAND_DISPLAY, or
//    GLFW cannot open it) or the Vulkan loader has no surface support.
//  - Sizes: size() in screen coordinates (mouse positions), framebufferSize() in pixels (high-DPI screens
//    differ); a minimised window has a zero framebuffer.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <vulkan/vulkan.h>

#include "core/error.h"

struct GLFWwindow;

namespace vkprt {

// What happened since the last poll(): key and button presses, mouse motion, scroll and dropped files.
struct InputEvents {
    std::vector<int> keysPressed;  // GLFW_KEY_*, including repeats
    std::vector<int> buttonsPressed, buttonsReleased; // GLFW_MOUSE_BUTTON_*
    glm::dvec2 cursorDelta{0.0};   // screen coordinates
    double scroll = 0.0;           // vertical wheel steps
    std::vector<std::string> dropped; // file paths dropped on the window
    bool resized = false;
};

class Window {
public:
    static Result<std::unique_ptr<Window>> create(uint32_t width, uint32_t height, const std::string& title);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    // The instance extensions a surface needs (after create()).
    static std::vector<std::string> requiredInstanceExtensions();
    Result<VkSurfaceKHR> createSurface(VkInstance instance);

    void poll();                              // processes events into events()
    void waitEvents();                        // blocks until an event (while minimised)
    const InputEvents& events() const { return events_; }
    bool shouldClose() const;
    void requestClose();
    glm::uvec2 framebufferSize() const;
    glm::dvec2 size() const;                 // screen coordinates (cursor units)
    glm::dvec2 cursorPixels() const;         // the cursor in framebuffer pixels
    glm::dvec2 cursor() const;
    bool keyDown(int key) const;
    bool buttonDown(int button) const;
    bool modifierDown(int mods) const; // GLFW_MOD_SHIFT / CONTROL / ALT
    void setTitle(const std::string& title);
    GLFWwindow* handle() const { return window_; }

private:
    Window() = default;
    static void onKey(GLFWwindow*, int key, int scancode, int action, int mods);
    static void onButton(GLFWwindow*, int button, int action, int mods);
    static void onScroll(GLFWwindow*, double x, double y);
    static void onDrop(GLFWwindow*, int count, const char** paths);
    static void onResize(GLFWwindow*, int width, int height);
    GLFWwindow* window_ = nullptr;
    InputEvents events_;
    glm::dvec2 lastCursor_{0.0};
    bool haveCursor_ = false;
};

} // namespace vkprt
