// src/viewer/window.cpp: GLFW set-up, callbacks and the Vulkan surface.
#include "viewer/window.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <mutex>

namespace vkprt {

namespace {
std::string lastGlfwError;
void onGlfwError(int, const char* description) { lastGlfwError = description ? description : "unknown error"; }
Window* self(GLFWwindow* w) { return static_cast<Window*>(glfwGetWindowUserPointer(w)); }
} // namespace

Result<std::unique_ptr<Window>> Window::create(uint32_t width, uint32_t height, const std::string& title) {
    const char* x11 = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if ((!x11 || !*x11) && (!wayland || !*wayland))
        return Error{"no display: neither DISPLAY nor WAYLAND_DISPLAY is set"};
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit()) return Error{"cannot open the display: " + lastGlfwError};
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        return Error{"GLFW found no Vulkan loader with surface support"};
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_TRUE); // high-DPI: the window keeps its apparent size
    GLFWwindow* w = glfwCreateWindow(int(width), int(height), title.c_str(), nullptr, nullptr);
    if (!w) {
        glfwTerminate();
        return Error{"cannot create a window: " + lastGlfwError};
    }
    std::unique_ptr<Window> window(new Window());
    window->window_ = w;
    glfwSetWindowUserPointer(w, window.get());
    glfwSetKeyCallback(w, onKey);
    glfwSetMouseButtonCallback(w, onButton);
    glfwSetScrollCallback(w, onScroll);
    glfwSetDropCallback(w, onDrop);
    glfwSetFramebufferSizeCallback(w, onResize);
    return window;
}

Window::~Window() {
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
}

std::vector<std::string> Window::requiredInstanceExtensions() {
    uint32_t count = 0;
    const char** names = glfwGetRequiredInstanceExtensions(&count);
    std::vector<std::string> out;
    for (uint32_t i = 0; i < count; ++i) out.emplace_back(names[i]);
    return out;
}

Result<VkSurfaceKHR> Window::createSurface(VkInstance instance) {
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    VkResult r = glfwCreateWindowSurface(instance, window_, nullptr, &surface);
    if (r != VK_SUCCESS) return Error{"cannot create a Vulkan surface for the window (VkResult " + std::to_string(r) + ")"};
    return surface;
}

void Window::poll() {
    events_ = InputEvents{};
    glfwPollEvents();
    glm::dvec2 c = cursor();
    if (haveCursor_) events_.cursorDelta = c - lastCursor_;
    lastCursor_ = c;
    haveCursor_ = true;
}

void Window::waitEvents() { glfwWaitEventsTimeout(0.1); }
bool Window::shouldClose() const { return glfwWindowShouldClose(window_); }
void Window::requestClose() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }

glm::uvec2 Window::framebufferSize() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return {uint32_t(std::max(w, 0)), uint32_t(std::max(h, 0))};
}

glm::dvec2 Window::size() const {
    int w = 0, h = 0;
    glfwGetWindowSize(window_, &w, &h);
    return {double(w), double(h)};
}

glm::dvec2 Window::cursorPixels() const {
    glm::dvec2 s = size(), fb = glm::dvec2(framebufferSize());
    return s.x > 0 && s.y > 0 ? cursor() * (fb / s) : cursor();
}

glm::dvec2 Window::cursor() const {
    double x = 0, y = 0;
    glfwGetCursorPos(window_, &x, &y);
    return {x, y};
}

bool Window::keyDown(int key) const { return glfwGetKey(window_, key) == GLFW_PRESS; }
bool Window::buttonDown(int button) const { return glfwGetMouseButton(window_, button) == GLFW_PRESS; }
bool Window::modifierDown(int mods) const {
    bool shift = keyDown(GLFW_KEY_LEFT_SHIFT) || keyDown(GLFW_KEY_RIGHT_SHIFT);
    bool ctrl = keyDown(GLFW_KEY_LEFT_CONTROL) || keyDown(GLFW_KEY_RIGHT_CONTROL);
    bool alt = keyDown(GLFW_KEY_LEFT_ALT) || keyDown(GLFW_KEY_RIGHT_ALT);
    return ((mods & GLFW_MOD_SHIFT) && shift) || ((mods & GLFW_MOD_CONTROL) && ctrl) || ((mods & GLFW_MOD_ALT) && alt);
}
void Window::setTitle(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }

void Window::onKey(GLFWwindow* w, int key, int, int action, int) {
    if (action == GLFW_PRESS || action == GLFW_REPEAT) self(w)->events_.keysPressed.push_back(key);
}
void Window::onButton(GLFWwindow* w, int button, int action, int) {
    (action == GLFW_PRESS ? self(w)->events_.buttonsPressed : self(w)->events_.buttonsReleased).push_back(button);
}
void Window::onScroll(GLFWwindow* w, double, double y) { self(w)->events_.scroll += y; }
void Window::onDrop(GLFWwindow* w, int count, const char** paths) {
    for (int i = 0; i < count; ++i) self(w)->events_.dropped.emplace_back(paths[i]);
}
void Window::onResize(GLFWwindow* w, int, int) { self(w)->events_.resized = true; }

} // namespace vkprt
