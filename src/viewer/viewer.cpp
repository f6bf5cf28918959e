// src/viewer/viewer.cpp: the viewer itself: setting up (the scene, the window, the device, the presenter, the HUD,
// the session), the frame loop (input through Controls, the HUD panel, the screenshots, the frame through
// Presenter; the pacing, session time, script and report are session/runner.h's, as in `vkprt bench`), the event
// lines it prints for whoever drives it (tests/cli/viewer_test.sh waits for them instead of the clock), and the
// exit report.
#include "viewer/viewer.h"

#include <sys/stat.h>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>

#include "core/check.h"
#include "core/exit_status.h"
#include "core/log.h"
#include "core/paths.h"
#include "image/image_io.h"
#include "math/sh.h"
#include "session/runner.h"
#include "transfer/cache.h"

#include "viewer/controls.h"
#include "viewer/hud.h"
#include "viewer/interaction.h"
#include "viewer/presenter.h"
#include "viewer/swapchain.h"
#include "viewer/window.h"

namespace vkprt {

namespace {
using Clock = std::chrono::steady_clock;
using paths::kDefaultProbe;
using paths::resolveDataPath;

int userError(const std::string& message) {
    log::failure(message);
    return kExitUsage;
}

// One line on stdout for an event that a test or a script driving the window waits for, flushed at once:
//   capture N written: PATH          the N-th capture or screenshot of the run is complete at PATH
//   selected NAME, selection cleared a click picked an object, or nothing
//   drag started: NAME               a press on the selection began dragging it
//   drag ended: NAME at (X, Y, Z)    the button was released; the object's origin, world space
//   update settled: ...              no update runs any more: every edit so far is on screen at its full count
//   first frame: T s after start, the first bake P% done   the first frame was presented (T: since run() began)
//   first bake settled: ...          a progressive first bake is done (and the cache written, or why not)
//   cache: ...                       the bake cache at start: loaded, none yet, or stale (rebaking)
void printEvent(const std::string& line) {
    std::fputs((line + "\n").c_str(), stdout);
    std::fflush(stdout);
}

std::string fileName(const std::string& path) { return std::filesystem::path(path).filename().string(); }

std::vector<std::string> bundledProbes() {
    std::vector<std::string> out;
    std::error_code ec;
    Result<std::string> dir = resolveDataPath("scenes/probes");
    if (!dir) return out; // nothing to cycle through; the default probe's load names a missing data folder
    for (const auto& e : std::filesystem::directory_iterator(*dir, ec)) {
        std::string ext = e.path().extension().string();
        if (ext == ".hdr" || ext == ".exr") out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());
    return out;
}

Bounds worldBoundsOf(const Scene& scene, uint32_t object) {
    const Object& o = scene.objects[object];
    const Bounds& b = scene.meshes[o.mesh].bounds;
    Bounds out;
    for (int i = 0; i < 8; ++i)
        out.extend(glm::vec3(o.worldFromObject * glm::vec4((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y,
                                                          (i & 4) ? b.max.z : b.min.z, 1.0f)));
    return out;
}

// The Session as what the controls act on, with the probe given on the command line.
class SessionTarget final : public ControlTarget {
public:
    SessionTarget(Session& session, const Probe& given) : s_(session), given_(given) {}
    std::optional<Pick> pick(const Ray& ray) const override { return vkprt::pick(s_.bvh(), ray); }
    uint32_t objectCount() const override { return uint32_t(s_.scene().objects.size()); }
    std::string objectName(uint32_t o) const override { return s_.scene().objects[o].name; }
    Bounds objectWorldBounds(uint32_t o) const override { return worldBoundsOf(s_.scene(), o); }
    ObjectState objectState(uint32_t o) const override {
        return ObjectState{s_.scene().objects[o].worldFromObject, s_.deformation(o)};
    }
    void setObjectState(uint32_t o, const ObjectState& state) override {
        const ObjectState now = objectState(o);
        if (now.worldFromObject != state.worldFromObject) s_.setTransform(o, state.worldFromObject);
        if (!(now.deformation.kind == state.deformation.kind && now.deformation.amount == state.deformation.amount &&
              now.deformation.frequency == state.deformation.frequency))
            s_.setDeformation(o, state.deformation);
    }
    Camera camera() const override { return s_.camera(); }
    void setCamera(const Camera& camera) override { s_.setCamera(camera); }
    glm::mat3 lightingRotation() const override { return s_.lightingRotation(); }
    void setLightingRotation(const glm::mat3& r) override { s_.setLightingRotation(r); }
    void showProbe() override { s_.setProbe(given_); }
    bool showProbeFile(const std::string& path) override {
        Result<Probe> p = loadProbe(path);
        if (!p) {
            log::failure(p.error().message); // the viewer goes on
            return false;
        }
        s_.setProbe(*p);
        return true;
    }
    void showSun(const SunLight& sun) override {
        glm::vec3 dir(std::cos(sun.elevation) * std::sin(sun.azimuth), std::sin(sun.elevation),
                      std::cos(sun.elevation) * std::cos(sun.azimuth));
        sh::DirectionalLight light;
        light.direction = dir;
        light.irradiance = glm::vec3(sun.irradiance);
        light.angularRadius = glm::radians(sun.radiusDegrees);
        s_.setLightingRotation(glm::mat3(1.0f));
        s_.setProbe(makeSunSkyProbe(dir, light.angularRadius, light.irradiance, glm::vec3(sun.sky)),
                    sh::projectSunSky(light, glm::vec3(sun.sky), sh::kMaxBands));
    }
    ScenePass::DisplayMode displayMode() const override { return s_.displayMode(); }
    void setDisplayMode(ScenePass::DisplayMode mode) override { s_.setDisplayMode(mode); }
    float ambient() const override { return s_.ambient(); }
    void setAmbient(float strength) override { s_.setAmbient(strength); }
    bool background() const override { return s_.background(); }
    void setBackground(bool on) override { s_.setBackground(on); }
    uint32_t displayFlags() const override { return s_.displayFlags(); }
    void setDisplayFlags(uint32_t flags) override { s_.setDisplayFlags(flags); }
    int bands() const override { return s_.transferSettings().bands; }
    int shownBands() const override { return s_.shownBands(); }
    void setShownBands(int bands) override { s_.setShownBands(bands); }
    float exposure() const override { return s_.exposure(); }
    uint32_t toneCurve() const override { return s_.toneCurve(); }
    void setToneMap(float exposure, uint32_t curve) override { s_.setToneMap(exposure, curve); }

private:
    Session& s_;
    const Probe& given_;
};

// The captures and screenshots of the run, numbered from 1 in the order requested, and the "capture N written"
// lines for them. The session writes captures beside the frame loop: a PNG is written to a temporary name and
// renamed into place, so once its path names another file (device and inode) than when it was requested, it is
// complete.
class CaptureLog {
public:
    void requested(const std::string& path) {
        all_.push_back(path);
        pending_.push_back({all_.size(), path, identity(path)});
    }
    void written(const std::string& path) { // a file complete already (the window screenshot)
        all_.push_back(path);
        printEvent("capture " + std::to_string(all_.size()) + " written: " + path);
    }
    void reportWritten() {
        std::erase_if(pending_, [](const Pending& c) {
            const std::optional<Identity> now = identity(c.path);
            if (!now || now == c.was) return false;
            printEvent("capture " + std::to_string(c.number) + " written: " + c.path);
            return true;
        });
    }
    const std::vector<std::string>& all() const { return all_; }

private:
    using Identity = std::pair<dev_t, ino_t>;
    static std::optional<Identity> identity(const std::string& path) {
        struct stat st{};
        if (::stat(path.c_str(), &st) != 0) return std::nullopt;
        return Identity{st.st_dev, st.st_ino};
    }
    struct Pending {
        size_t number;
        std::string path;
        std::optional<Identity> was;
    };
    std::vector<std::string> all_;
    std::vector<Pending> pending_;
};

class Viewer {
public:
    explicit Viewer(const ViewerOptions& options)
        : options_(options), hostShare_(1000.0 / options.session.targetHz, 0.25) {}
    int run();

private:
    int load();
    int open();
    void startSession();
    void loop();
    void beginFrame();
    ControlInput readInput() const;
    std::optional<std::string> handle(const Controls::Requests& requests); // returns the screenshot asked for
    void drawHud();
    void scriptAndScreenshots(std::optional<std::string> screenshot);
    bool submitFrame(bool resized);
    bool afterFrame();
    bool writeWindowShot();
    void updateTitle();
    void reportSettled();
    void reportFirstBake();
    int finish();
    int writeReport();

    const ViewerOptions& options_;
    // loaded before the window opens
    PresentMode requestedMode_ = PresentMode::Fifo;
    std::optional<Scene> scene_; // moved into the session
    std::optional<Camera> fileCamera_; // the file's camera the session starts from (SessionOptions::camera)
    std::optional<Script> script_;
    std::string probePath_;
    std::optional<Probe> probe_;
    std::map<std::string, Probe> scriptProbes_;
    Bounds bounds_;
    std::string scenePath_;
    std::string cacheFile_; // the bake cache file, "" for none
    uint64_t cacheKey_ = 0;
    std::shared_ptr<const transfer::Result> cachedBake_; // the cache's bake, when it matched
    Clock::time_point started_ = Clock::now();
    bool firstFrameReported_ = false;
    // the window, the device and the session (destroyed in reverse)
    std::unique_ptr<Window> window_;
    std::unique_ptr<vk::Context> ctx_;
    std::unique_ptr<Presenter> presenter_;
    std::unique_ptr<Hud> hud_;
    SessionOptions so_;
    std::unique_ptr<Session> session_;
    std::unique_ptr<SessionTarget> target_;
    std::optional<SessionRunner> runner_; // the frame cap, session time and the script (from loop() on)
    std::optional<Controls> controls_;
    HudPanel panel_;
    // the run
    CaptureLog captures_;
    std::vector<FrameRecord> allFrames_; // finished frames, for the graph and the report
    MemoryTrack memory_;                 // --report: the run's memory figures, sampled after each frame
    std::optional<std::string> windowShot_; // the next presented image, HUD included, goes to this PNG
    bool windowShotArmed_ = false, screenshotTaken_ = false;
    Clock::time_point now_, lastTitle_, lastFrame_;
    double t_ = 0.0, dt_ = 0.0;
    glm::uvec2 size_{0, 0}; // this frame's framebuffer
    // There the host's share of a frame is measured too (Presenter::defersPresent): per frame, the time the loop
    // was busy (all but the frame cap's sleep) minus the device time; its median over the last frames is reserved
    // out of the update's budget (Session::setHostReserveMs), so that batches fill what the window leaves of
    // each frame. At most a quarter of the frame: a host slowed down far more than the device (validation
    // layers, a loaded machine) would otherwise leave the update only its minimum share (kMinUpdateShare).
    HostShare hostShare_;
    std::optional<Clock::time_point> busySince_;
    bool wasUpdating_ = false;
    size_t updatesSettled_ = 0; // update records already described by an "update settled" line
    std::optional<std::string> failure_;
};

int Viewer::run() {
    if (int status = load(); status != kExitOk) return status;
    if (int status = open(); status != kExitOk) return status;
    if (Status st = checkTransferLimits(*ctx_, uint32_t(scene_->vertexCount()), options_.session.settings); !st)
        return userError(scenePath_ + ": " + st.error().message);
    startSession();
    loop();
    return finish();
}

// The scene, the script and the probes: everything a bad argument can make fail, before a window opens.
int Viewer::load() {
    Result<PresentMode> mode = parsePresentMode(options_.presentMode);
    if (!mode) return userError("--present: " + mode.error().message);
    requestedMode_ = *mode;
    Result<Scene> scene = loadScene(options_.scene, options_.load);
    if (!scene) return userError(scene.error().message);
    Result<std::optional<Camera>> camera = fileCamera(*scene, options_.cameraNode);
    if (!camera) return userError(camera.error().message);
    fileCamera_ = *camera;
    if (!options_.script.empty()) {
        Result<Script> s = loadScript(options_.script);
        if (!s) return userError(s.error().message);
        if (Status c = checkObjects(*s, *scene); !c) return userError(c.error().message);
        script_ = std::move(s.value());
    }
    Result<std::string> resolvedProbe = options_.probe.empty() ? resolveDataPath(kDefaultProbe) : options_.probe;
    if (!resolvedProbe) return userError(resolvedProbe.error().message);
    probePath_ = *resolvedProbe;
    Result<Probe> probe = loadProbe(probePath_, options_.probeLayout);
    if (!probe) return userError(probe.error().message);
    probe_ = std::move(probe.value());
    if (script_) {
        Result<std::map<std::string, Probe>> p = loadScriptProbes(*script_);
        if (!p) return userError(p.error().message);
        scriptProbes_ = std::move(p.value());
    }
    bounds_ = scene->worldBounds();
    scenePath_ = scene->path;
    if (!options_.cacheDir.empty() && !script_) { // a script's replay starts from its own bake, as bench does
        transfer::CacheLookup found = transfer::lookUpCache(options_.cacheDir, *scene, scenePath_,
                                                            options_.session.settings, loadVariant(options_.load));
        cacheKey_ = found.key;
        cacheFile_ = found.file;
        transfer::CacheLoad& cached = found.load;
        if (cached.state == transfer::CacheState::Loaded) {
            cachedBake_ = std::make_shared<transfer::Result>(std::move(cached.result));
            printEvent("cache: loaded " + cacheFile_);
        } else if (cached.state == transfer::CacheState::Missing) {
            printEvent("cache: none yet at " + cacheFile_);
        } else {
            log::warning(cached.message);
        }
    }
    scene_ = std::move(scene.value());
    return kExitOk;
}

// The window, the device, the swapchain (in the presenter) and the HUD.
int Viewer::open() {
    Result<std::unique_ptr<Window>> window =
        Window::create(options_.session.width, options_.session.height, "vkprt - " + scenePath_);
    if (!window) return userError(window.error().message);
    window_ = std::move(window.value());
    vk::ContextOptions co;
    co.validate = options_.validate;
    co.synchronizationValidation = options_.validateSync;
    co.deviceSelector = options_.device;
    co.instanceExtensions = Window::requiredInstanceExtensions();
    co.deviceExtensions = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
    Result<std::unique_ptr<vk::Context>> ctx = vk::Context::create(co);
    if (!ctx) {
        log::failure(ctx.error().message);
        return vk::contextFailureStatus(ctx.error());
    }
    ctx_ = std::move(ctx.value());
    Result<VkSurfaceKHR> surface = window_->createSurface(ctx_->instance());
    if (!surface) return userError(surface.error().message);
    const glm::uvec2 fb = window_->framebufferSize();
    Result<std::unique_ptr<Swapchain>> swapchain =
        Swapchain::create(*ctx_, *surface, requestedMode_, {std::max(fb.x, 1u), std::max(fb.y, 1u)});
    if (!swapchain) return userError(swapchain.error().message);
    presenter_ = std::make_unique<Presenter>(*ctx_, std::move(swapchain.value()));
    if (options_.hud) {
        Result<std::unique_ptr<Hud>> h = Hud::create(*ctx_, *window_, presenter_->swapchain());
        if (!h) return userError(h.error().message);
        hud_ = std::move(h.value());
    }
    return kExitOk;
}

// The session (its bake) and the controls; then the line that says frames begin.
void Viewer::startSession() {
    const Swapchain& swapchain = presenter_->swapchain();
    so_ = options_.session;
    so_.camera = fileCamera_;
    if (swapchain.format() == VK_FORMAT_B8G8R8A8_SRGB || swapchain.format() == VK_FORMAT_R8G8B8A8_SRGB)
        so_.colorFormat = swapchain.format(); // presenting is then a copy
    so_.width = std::max(swapchain.extent().width, 1u);
    so_.height = std::max(swapchain.extent().height, 1u);
    so_.cached = std::move(cachedBake_);
    so_.progressiveStart = !script_; // a script replays a bench: it starts from the bake
    session_ = std::make_unique<Session>(*ctx_, std::move(*scene_), *probe_, so_);
    scene_.reset();
    session_->setDisplayMode(options_.display);
    session_->setDisplayFlags(options_.displayFlags);
    session_->setShownBands(options_.shownBands);
    target_ = std::make_unique<SessionTarget>(*session_, *probe_);
    ControlConfig config;
    config.sceneBounds = bounds_;
    config.givenProbe = probePath_;
    config.probes = bundledProbes();
    config.captureDir = options_.captureDir;
    config.showHelp = options_.showHelp;
    config.directional = options_.directional;
    controls_.emplace(std::move(config));
    if (!options_.windowScreenshot.empty() && options_.screenshotAfter < 0.0) windowShot_ = options_.windowScreenshot;
    windowShotArmed_ = options_.windowScreenshot.empty();
    std::printf("vkprt view: %s on %s, present mode %s (press H for the controls)\n", scenePath_.c_str(),
                ctx_->deviceInfo().name.c_str(), presentModeName(swapchain.mode()));
    std::fflush(stdout); // the line says frames begin, the bake done or running behind them (tests wait for it)
}

// Frames until the window closes (a key, the script's end, the screenshot or a failure closes it).
void Viewer::loop() {
    std::optional<ScriptDriver> driver;
    if (script_) driver.emplace(*script_, std::move(scriptProbes_), bounds_, options_.captureDir);
    // Session time: --fixed-step's, or the clock, limited to SessionClock::kMaxStep a frame while a script plays
    // (a stall never jumps over a script's events and captures: a replay shows every step).
    const Clock::time_point start = Clock::now();
    runner_.emplace(*session_, std::move(driver),
                    RunnerOptions{options_.frameCapHz, options_.fixedStep, /*limitScriptStep=*/true}, start);
    lastTitle_ = lastFrame_ = start;
    Window& win = *window_;
    while (!win.shouldClose()) {
        beginFrame();
        const bool resized = win.events().resized;
        ControlInput input = readInput();
        size_ = input.framebuffer;
        const std::optional<std::string> screenshot = handle(controls_->apply(input, *target_));
        if (hud_) drawHud();
        controls_->commit(*target_);
        scriptAndScreenshots(screenshot);
        if (!submitFrame(resized)) continue;
        if (!afterFrame()) break;
    }
}

// Paces the frame (--frame-cap), polls the window, starts the HUD's frame, advances session time.
void Viewer::beginFrame() {
    if (presenter_->defersPresent() && busySince_) {
        const double busyMs = std::chrono::duration<double, std::milli>(Clock::now() - *busySince_).count();
        session_->setHostReserveMs(hostShare_.add(busyMs, session_->lastDeviceMs()));
    }
    runner_->pace();
    busySince_ = Clock::now();
    window_->poll();
    if (hud_) hud_->newFrame();
    for (FrameRecord& f : session_->takeFrames()) allFrames_.push_back(f);
    now_ = Clock::now();
    dt_ = std::chrono::duration<double>(now_ - lastFrame_).count();
    lastFrame_ = now_;
    t_ = runner_->advance(now_);
}

// The poll's input for the controls, less what the HUD takes.
ControlInput Viewer::readInput() const {
    const Window& win = *window_;
    ControlInput in;
    in.events = win.events();
    for (int k : Controls::kHeldKeys)
        if (win.keyDown(k)) in.keysDown.insert(k);
    for (int b : {GLFW_MOUSE_BUTTON_LEFT, GLFW_MOUSE_BUTTON_MIDDLE, GLFW_MOUSE_BUTTON_RIGHT})
        if (win.buttonDown(b)) in.buttonsDown.insert(b);
    for (int m : {GLFW_MOD_SHIFT, GLFW_MOD_CONTROL, GLFW_MOD_ALT})
        if (win.modifierDown(m)) in.modifiers |= m;
    in.cursorPixels = win.cursorPixels();
    in.framebuffer = win.framebufferSize();
    in.dt = dt_;
    in.mouseFree = !hud_ || !hud_->wantsMouse();
    in.keysFree = !hud_ || !hud_->wantsKeyboard();
    return in;
}

std::optional<std::string> Viewer::handle(const Controls::Requests& requests) {
    for (const std::string& line : requests.events) printEvent(line);
    if (requests.quit) window_->requestClose();
    if (requests.helpToggled && !hud_) {
        std::fputs(kViewerHelp, stdout);
        std::fflush(stdout);
    }
    if (requests.nextPresentMode) presenter_->setMode(PresentMode((int(presenter_->mode()) + 1) % 3));
    if (requests.windowShot) windowShot_ = requests.windowShot;
    return requests.screenshot;
}

void Viewer::drawHud() {
    HudPanel::Frame frame;
    frame.sceneName = fileName(scenePath_);
    frame.deviceName = ctx_->deviceInfo().name;
    frame.frames = &allFrames_;
    frame.dt = dt_;
    frame.time = t_;
    frame.hostPresents = presenter_->defersPresent();
    frame.collapsed = options_.hudCollapsed;
    PresentMode mode = presenter_->mode();
    if (panel_.draw(frame, *session_, *controls_, *target_, mode)) presenter_->setMode(mode);
}

// The script's events and captures due by now, and the screenshots: a key's, or --screenshot-after's.
void Viewer::scriptAndScreenshots(std::optional<std::string> screenshot) {
    for (const std::string& c : runner_->applyScript()) captures_.requested(c);
    const bool due = options_.screenshotAfter >= 0.0 && t_ >= options_.screenshotAfter;
    if (due && !windowShotArmed_) {
        windowShot_ = options_.windowScreenshot;
        windowShotArmed_ = true;
    }
    if (due && !screenshotTaken_) {
        screenshot = options_.screenshot.empty()
                         ? (std::filesystem::path(options_.captureDir) / "screenshot.png").string()
                         : options_.screenshot;
        screenshotTaken_ = true;
    }
    if (screenshot) {
        session_->requestCapture(*screenshot);
        captures_.requested(*screenshot);
    }
}

// Renders the frame into an acquired image and presents it; false: nothing was rendered (minimised, or the
// swapchain out of date).
bool Viewer::submitFrame(bool resized) {
    if (size_.x == 0 || size_.y == 0) { // minimised: nothing to present
        presenter_->flush();
        if (hud_) hud_->skipFrame();
        window_->waitEvents();
        return false;
    }
    if (presenter_->fit(size_, resized)) {
        const Swapchain& swapchain = presenter_->swapchain();
        if (hud_) hud_->swapchainRecreated(swapchain);
        session_->resize(swapchain.extent().width, swapchain.extent().height);
    }
    session_->waitForNextSlot();
    const uint32_t slot = session_->nextSlot();
    const std::optional<uint32_t> index = presenter_->acquire(slot);
    if (!index) {
        if (hud_) hud_->skipFrame();
        return false;
    }
    if (windowShot_ && !presenter_->prepareWindowShot()) windowShot_.reset();
    const bool shot = presenter_->windowShotPending();
    Session::FrameOutput out;
    out.record = [&](VkCommandBuffer cmd, const vk::Image& color, VkImageLayout layout) {
        presenter_->recordCopy(cmd, color, layout, *index, hud_ != nullptr);
        session_->endPass(FramePass::Present);
        if (hud_) hud_->record(cmd, *index);
        if (shot) presenter_->recordWindowShot(cmd, *index);
        if (hud_ || shot) session_->endPass(FramePass::Hud);
    };
    out.waits = {presenter_->wait(slot)};
    out.signals = {presenter_->signal(*index)};
    session_->frame(t_, &out);
    if (!options_.report.empty()) memory_.sample(*session_, allFrames_.capacity() * sizeof(FrameRecord));
    presenter_->present(*index);
    return true;
}

// After a frame: the window screenshot, the title, the captures written, "update settled", whether to quit.
// False: a failure ends the run.
bool Viewer::afterFrame() {
    if (presenter_->windowShotPending() && !writeWindowShot()) return false;
    if (std::chrono::duration<double>(now_ - lastTitle_).count() > 0.5) {
        lastTitle_ = now_;
        updateTitle();
    }
    if (session_->captureError()) {
        failure_ = session_->captureError()->message;
        return false;
    }
    captures_.reportWritten();
    reportFirstBake();
    reportSettled();
    if (options_.screenshotAfter >= 0.0 && screenshotTaken_ && !script_) window_->requestClose();
    if (options_.exitAfterScript && (!script_ || runner_->scriptFinished()) && !session_->updating())
        window_->requestClose();
    return true;
}

bool Viewer::writeWindowShot() {
    if (Status st = presenter_->writeWindowShot(*windowShot_, session_->lastGraphicsTicket()); !st) {
        failure_ = st.error().message;
        return false;
    }
    captures_.written(*windowShot_);
    windowShot_.reset();
    if (options_.screenshotAfter >= 0.0 && !script_) window_->requestClose();
    return true;
}

void Viewer::updateTitle() {
    const std::optional<uint32_t>& selected = controls_->state().selected;
    const std::string name = selected ? target_->objectName(*selected) : "";
    char title[256];
    std::snprintf(title, sizeof title, "vkprt - %s - %.1f fps%s%s%s", fileName(scenePath_).c_str(),
                  dt_ > 0 ? 1.0 / dt_ : 0.0, session_->currentUpdate() ? " - updating" : "",
                  selected ? " - selected: " : "", name.c_str());
    window_->setTitle(title);
}

// The first presented frame (how long after start, how much of the first bake it shows), and a progressive first
// bake that settled: written to the cache.
void Viewer::reportFirstBake() {
    if (!firstFrameReported_) {
        firstFrameReported_ = true;
        const double total = double(session_->inputs().vertices.size()) * session_->transferSettings().samples;
        const double left = session_->firstBakeRunning() ? double(session_->planner().remainingSamples()) : 0.0;
        char line[160];
        std::snprintf(line, sizeof line, "first frame: %.2f s after start, the first bake %.0f%% done",
                      std::chrono::duration<double>(Clock::now() - started_).count(),
                      total > 0.0 ? 100.0 * (1.0 - left / total) : 100.0);
        printEvent(line);
    }
    std::optional<transfer::Result> baked = session_->takeFirstBake();
    if (!baked) return;
    char line[160];
    std::snprintf(line, sizeof line, "first bake settled: %u vertices in %.2f s", baked->vertexCount, baked->seconds);
    std::string text = line;
    if (!cacheFile_.empty()) {
        baked->device = ctx_->deviceInfo().name;
        Status st = transfer::saveCache(cacheFile_, cacheKey_, session_->transferSettings(), *baked, scenePath_);
        text += st ? "; wrote " + cacheFile_ : "; " + st.error().message;
        if (!st) log::warning(st.error().message);
    }
    printEvent(text);
}

// Edits are applied by session->frame(), so when no update runs after it, every edit made so far is shown at
// its full sample count (the update ends with the frame that shows its last jobs).
void Viewer::reportSettled() {
    const bool updatingNow = session_->updating();
    if (wasUpdating_ && !updatingNow) {
        std::string line = "update settled";
        if (session_->updates().size() > updatesSettled_) {
            const UpdateRecord& u = session_->updates().back();
            char detail[128];
            std::snprintf(detail, sizeof detail, ": %u edit(s), %u vertices, %.2f s of session time", u.edits,
                          u.vertices, u.end - u.start);
            line += detail;
        }
        printEvent(line);
        updatesSettled_ = session_->updates().size();
    }
    wasUpdating_ = updatingNow;
}

// The last present, the session's last frames, the captures, the report; then the exit status.
int Viewer::finish() {
    presenter_->flush();
    session_->finish();
    if (session_->captureError() && !failure_) failure_ = session_->captureError()->message;
    captures_.reportWritten();
    for (const std::string& c : captures_.all()) std::printf("wrote %s\n", c.c_str());
    const int status = options_.report.empty() ? kExitOk : writeReport();
    // Torn down before the validation messages are counted, so that teardown is checked too.
    target_.reset();
    runner_.reset(); // it refers to the session
    session_.reset();
    hud_.reset();
    presenter_.reset();
    if (failure_) {
        log::failure(*failure_);
        return kExitUsage;
    }
    if (ctx_->validationMessageCount() != 0) return kExitFailure;
    return status;
}

// The bench's report of the run: every frame (those the HUD kept, then the session's last), the updates, the
// captures and screenshots; and the bench's two frame-time lines.
int Viewer::writeReport() {
    BenchOptions run;
    run.session = so_;
    run.frameCapHz = options_.frameCapHz;
    run.fixedStep = options_.fixedStep;
    BenchReport report = startReport(session_->scene(), script_ ? script_->name : "", ctx_->deviceInfo().name, run);
    collectReport(report, *session_, std::move(allFrames_), 5);
    report.captures = captures_.all();
    report.memory = memory_.summary();
    if (Status s = writeReportFile(options_.report, report); !s) {
        log::failure(s.error().message);
        return kExitUsage;
    }
    printFrameTimes(report);
    if (report.memory.frames > 0) std::printf("%s\n", memoryLine(report.memory).c_str());
    std::printf("report: %s\n", options_.report.c_str());
    return kExitOk;
}
} // namespace

int runViewer(const ViewerOptions& options) {
    Viewer viewer(options);
    return viewer.run();
}

} // namespace vkprt
