// src/vk/resources.h: Buffer and Image, each owning one Vulkan object and its memory (move-only, RAII),
// and the synchronization2 barrier helpers that sit next to the work they protect.
#pragma once

#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <vector>

#include <vulkan/vulkan.h>

#include "vk/context.h"

namespace vkprt::vk {

// The device memory that Buffers and Images hold now, in bytes (their allocations' sizes): what the soak watches.
uint64_t liveDeviceMemoryBytes();

enum class MemoryKind {
    DeviceLocal, // GPU-only; uploads go through a staging buffer unless it is also host-visible
    Upload,      // host-visible, coherent, mapped: the CPU writes, the GPU reads
    Readback,    // host-visible, cached when possible, mapped: the GPU writes, the CPU reads
};

class Buffer {
public:
    Buffer() = default;
    // `sharedFamilies`: the queue families that use the buffer when there are several (concurrent sharing, no
    // ownership transfers); empty or one family: exclusive.
    Buffer(Context& ctx, VkDeviceSize sizeBytes, VkBufferUsageFlags usage, MemoryKind kind, const char* name = nullptr,
           std::span<const uint32_t> sharedFamilies = {});
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;
    ~Buffer();

    VkBuffer handle() const { return buffer_; }
    VkDeviceSize size() const { return size_; }
    void* mapped() const { return mapped_; } // null unless host-visible
    explicit operator bool() const { return buffer_ != VK_NULL_HANDLE; }

    // Makes host writes visible / device writes visible to the host on non-coherent memory.
    void flush() const;
    void invalidate() const;

private:
    void release();
    VkDevice device_ = VK_NULL_HANDLE;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0;
    void* mapped_ = nullptr;
    bool coherent_ = true;
    VkDeviceSize memoryBytes_ = 0; // its allocation (liveDeviceMemoryBytes)
    uint32_t heap_ = 0;            // the memory heap it came from
};

// A device-local buffer holding `bytes`, staged through an upload buffer when it is not host-visible.
Buffer uploadBuffer(Context& ctx, const void* bytes, VkDeviceSize sizeBytes, VkBufferUsageFlags usage,
                    const char* name = nullptr, std::span<const uint32_t> sharedFamilies = {});

// The same, with the contents written by `fill` straight into mapped memory (no intermediate copy on devices
// whose device-local memory is host-visible, such as lavapipe).
Buffer uploadBuffer(Context& ctx, VkDeviceSize sizeBytes, VkBufferUsageFlags usage, const char* name,
                    const std::function<void(void*)>& fill, std::span<const uint32_t> sharedFamilies = {});

template <class T>
Buffer uploadBuffer(Context& ctx, std::span<const T> data, VkBufferUsageFlags usage, const char* name = nullptr,
                    std::span<const uint32_t> sharedFamilies = {}) {
    return uploadBuffer(ctx, data.data(), data.size_bytes(), usage, name, sharedFamilies);
}

// A host-visible staging ring for uploads recorded into command buffers: stage() copies bytes into it and
// returns where they sit, for a vkCmdCopyBuffer in the same frame. reset() forgets everything staged; call it
// only once the GPU has finished every command that reads it (a Scheduler keeps one per frame slot). It grows
// by doubling; a buffer it outgrew lives until the next reset().
class UploadArena {
public:
    UploadArena(Context& ctx, VkDeviceSize initialBytes, const char* name);
    struct Slice {
        VkBuffer buffer = VK_NULL_HANDLE;
        VkDeviceSize offset = 0;
        void* mapped = nullptr;
    };
    Slice allocate(VkDeviceSize bytes, VkDeviceSize alignment = 16);
    Slice stage(const void* data, VkDeviceSize bytes) {
        Slice s = allocate(bytes);
        std::memcpy(s.mapped, data, bytes);
        return s;
    }
    void reset();
    VkDeviceSize used() const { return used_; }

private:
    Context& ctx_;
    const char* name_;
    Buffer buffer_;
    std::vector<Buffer> outgrown_;
    VkDeviceSize used_ = 0;
};

struct ImageDesc {
    uint32_t width = 1;
    uint32_t height = 1;
    VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
    VkImageUsageFlags usage = VK_IMAGE_USAGE_SAMPLED_BIT;
    VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
    uint32_t mipLevels = 1; // the view covers them all; each level halves the previous one (at least 1 texel)
};

class Image {
public:
    Image() = default;
    Image(Context& ctx, const ImageDesc& desc, const char* name = nullptr);
    Image(Image&& other) noexcept;
    Image& operator=(Image&& other) noexcept;
    Image(const Image&) = delete;
    Image& operator=(const Image&) = delete;
    ~Image();

    VkImage handle() const { return image_; }
    VkImageView view() const { return view_; }
    const ImageDesc& desc() const { return desc_; }

private:
    void release();
    VkDevice device_ = VK_NULL_HANDLE;
    VkImage image_ = VK_NULL_HANDLE;
    VkImageView view_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    ImageDesc desc_;
    VkDeviceSize memoryBytes_ = 0; // its allocation (liveDeviceMemoryBytes)
    uint32_t heap_ = 0;            // the memory heap it came from
};

class Sampler {
public:
    Sampler() = default;
    // `maxLod` > 0: trilinear filtering over mips 0 .. maxLod.
    Sampler(Context& ctx, VkFilter filter, VkSamplerAddressMode addressU, VkSamplerAddressMode addressV,
            float maxLod = 0.0f);
    Sampler(Sampler&& other) noexcept;
    Sampler& operator=(Sampler&& other) noexcept;
    ~Sampler();
    VkSampler handle() const { return sampler_; }

private:
    VkDevice device_ = VK_NULL_HANDLE;
    VkSampler sampler_ = VK_NULL_HANDLE;
};

// One image layout transition with its hazard (synchronization2), over every mip level.
struct ImageTransition {
    VkImageLayout from;
    VkImageLayout to;
    VkPipelineStageFlags2 srcStage;
    VkAccessFlags2 srcAccess;
    VkPipelineStageFlags2 dstStage;
    VkAccessFlags2 dstAccess;
};
void imageBarrier(VkCommandBuffer cmd, const Image& image, const ImageTransition& t);
// The same for an image this module does not own (a swapchain's): mip 0, layer 0 of `aspect`.
void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, const ImageTransition& t);
void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess);

// Uploads tightly packed texels into `image` and leaves it in SHADER_READ_ONLY_OPTIMAL: mip 0, or with
// several mip levels each level after the previous one (level l is max(1, width >> l) x max(1, height >> l)).
void uploadImage(Context& ctx, const Image& image, const void* texels, VkDeviceSize sizeBytes);

// Records a copy of mip 0 of `image` (in TRANSFER_SRC_OPTIMAL) into `buffer`, tightly packed.
void copyImageToBuffer(VkCommandBuffer cmd, const Image& image, const Buffer& buffer);

// The colour readback, recorded: the writes named by `written` (its layout, stages and accesses) -> a copy of
// mip 0 of the colour image into `buffer`, tightly packed (the image in TRANSFER_SRC_OPTIMAL meanwhile) -> the
// image in `after.layout` for what `after` names next (left in TRANSFER_SRC_OPTIMAL when that is its layout)
// -> the host reads `buffer` once the submission has finished. Files, captures and window screenshots use it.
struct Access {
    VkImageLayout layout;
    VkPipelineStageFlags2 stages;
    VkAccessFlags2 access;
};
void recordColorReadback(VkCommandBuffer cmd, VkImage image, VkExtent2D extent, const Buffer& buffer,
                         const Access& written, const Access& after);
void recordColorReadback(VkCommandBuffer cmd, const Image& image, const Buffer& buffer, const Access& written,
                         const Access& after);

} // namespace vkprt::vk
