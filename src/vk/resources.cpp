// src/vk/resources.cpp: Buffer, Image, Sampler, barriers and staging copies.
#include "vk/resources.h"

#include <array>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <string>
#include <utility>

#include "core/check.h"

namespace vkprt::vk {

namespace {
// Per memory heap, what this process's buffers and images hold there.
std::array<std::atomic<uint64_t>, VK_MAX_MEMORY_HEAPS>& liveHeaps() {
    static std::array<std::atomic<uint64_t>, VK_MAX_MEMORY_HEAPS> bytes{};
    return bytes;
}
std::atomic<uint64_t>& liveHeapMemory(uint32_t heap) { return liveHeaps()[std::min<uint32_t>(heap, VK_MAX_MEMORY_HEAPS - 1)]; }

std::string mib(uint64_t b) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f MiB", double(b) / double(1u << 20));
    return text;
}

// The scene does not fit the device's memory: refused with the sizes (LimitError: exit status 2), before the
// allocation when the heap's size says so, or when the allocation itself finds the memory full.
[[noreturn]] void throwOutOfMemory(const Context& ctx, uint32_t heap, VkDeviceSize bytes, const char* what,
                                   const char* name) {
    throw LimitError(std::string("the scene is too large for this device: its ") + (name ? name : "unnamed") + " " +
                     what + " needs " + mib(bytes) + " (" + std::to_string(bytes) + " bytes) of device memory, and " +
                     mib(liveHeapMemory(heap).load()) + " of the device's " + mib(ctx.memoryHeapBytes(heap)) +
                     " (memory heap " + std::to_string(heap) + ") are in use; bake fewer vertices (a smaller scene, "
                     "no --max-edge) or fewer bands");
}

// Allocates `req` from memory type `type` for a buffer or image.
VkDeviceMemory allocateFor(const Context& ctx, VkDevice device, const VkMemoryRequirements& req, uint32_t type,
                           const char* what, const char* name) {
    const uint32_t heap = ctx.memoryHeap(type);
    if (req.size > ctx.memoryHeapBytes(heap) - std::min(ctx.memoryHeapBytes(heap), liveHeapMemory(heap).load()))
        throwOutOfMemory(ctx, heap, req.size, what, name);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = type;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    const VkResult r = vkAllocateMemory(device, &alloc, nullptr, &memory);
    if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
        throwOutOfMemory(ctx, heap, req.size, what, name);
    if (r != VK_SUCCESS) throw VulkanError(__FILE__, __LINE__, "vkAllocateMemory(device, &alloc, nullptr, &memory)", r);
    liveHeapMemory(heap) += req.size;
    return memory;
}

void freeMemory(VkDevice device, VkDeviceMemory memory, uint32_t heap, VkDeviceSize bytes) {
    vkFreeMemory(device, memory, nullptr);
    liveHeapMemory(heap) -= bytes;
}
} // namespace

uint64_t liveDeviceMemoryBytes() {
    uint64_t sum = 0;
    for (const std::atomic<uint64_t>& heap : liveHeaps()) sum += heap.load();
    return sum;
}

// ---- Buffer -------------------------------------------------------------------------------------------

Buffer::Buffer(Context& ctx, VkDeviceSize sizeBytes, VkBufferUsageFlags usage, MemoryKind kind, const char* name,
               std::span<const uint32_t> sharedFamilies)
    : device_(ctx.device()), size_(sizeBytes) {
    PRT_ASSERT(sizeBytes > 0, "buffers must not be empty");
    // A storage buffer is bound whole: beyond the device's range no shader could read it. Refused before it
    // is made, with the sizes (LimitError: exit status 2).
    const uint64_t range = ctx.properties().limits.maxStorageBufferRange;
    if ((usage & VK_BUFFER_USAGE_STORAGE_BUFFER_BIT) && sizeBytes > range) {
        throw LimitError(std::string("the scene is too large for this device: its ") + (name ? name : "unnamed") +
                         " buffer needs " + mib(sizeBytes) + " (" + std::to_string(sizeBytes) +
                         " bytes), beyond the device's storage-buffer range of " + mib(range) + " (" +
                         std::to_string(range) + " bytes, maxStorageBufferRange); bake fewer vertices (a smaller "
                         "scene, no --max-edge) or fewer bands");
    }
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = sizeBytes;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    if (sharedFamilies.size() > 1) {
        info.sharingMode = VK_SHARING_MODE_CONCURRENT;
        info.queueFamilyIndexCount = uint32_t(sharedFamilies.size());
        info.pQueueFamilyIndices = sharedFamilies.data();
    }
    VK_CHECK(vkCreateBuffer(device_, &info, nullptr, &buffer_));
    if (name) ctx.setObjectName(VK_OBJECT_TYPE_BUFFER, reinterpret_cast<uint64_t>(buffer_), name);

    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, buffer_, &req);
    VkMemoryPropertyFlags required = 0, preferred = 0;
    switch (kind) {
    case MemoryKind::DeviceLocal: preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT; break;
    case MemoryKind::Upload:
        required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
        break;
    case MemoryKind::Readback:
        required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
        preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
        break;
    }
    uint32_t type = ctx.findMemoryType(req.memoryTypeBits, required, preferred);
    try {
        memory_ = allocateFor(ctx, device_, req, type, "buffer", name);
    } catch (...) {
        release();
        throw;
    }
    heap_ = ctx.memoryHeap(type);
    memoryBytes_ = req.size;
    VK_CHECK(vkBindBufferMemory(device_, buffer_, memory_, 0));
    VkMemoryPropertyFlags flags = ctx.memoryTypeFlags(type);
    coherent_ = (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
    if (flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) VK_CHECK(vkMapMemory(device_, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
}

Buffer::Buffer(Buffer&& o) noexcept
    : device_(std::exchange(o.device_, VK_NULL_HANDLE)), buffer_(std::exchange(o.buffer_, VK_NULL_HANDLE)),
      memory_(std::exchange(o.memory_, VK_NULL_HANDLE)), size_(std::exchange(o.size_, 0)),
      mapped_(std::exchange(o.mapped_, nullptr)), coherent_(o.coherent_),
      memoryBytes_(std::exchange(o.memoryBytes_, 0)), heap_(o.heap_) {}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
    if (this != &o) {
        release();
        device_ = std::exchange(o.device_, VK_NULL_HANDLE);
        buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
        memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
        size_ = std::exchange(o.size_, 0);
        mapped_ = std::exchange(o.mapped_, nullptr);
        coherent_ = o.coherent_;
        memoryBytes_ = std::exchange(o.memoryBytes_, 0);
        heap_ = o.heap_;
    }
    return *this;
}

Buffer::~Buffer() { release(); }

void Buffer::release() {
    if (buffer_) vkDestroyBuffer(device_, buffer_, nullptr);
    if (memory_) freeMemory(device_, memory_, heap_, memoryBytes_); // unmaps implicitly
    memoryBytes_ = 0;
    buffer_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    mapped_ = nullptr;
}

void Buffer::flush() const {
    if (coherent_ || !mapped_) return;
    VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, nullptr, memory_, 0, VK_WHOLE_SIZE};
    VK_CHECK(vkFlushMappedMemoryRanges(device_, 1, &range));
}

void Buffer::invalidate() const {
    if (coherent_ || !mapped_) return;
    VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, nullptr, memory_, 0, VK_WHOLE_SIZE};
    VK_CHECK(vkInvalidateMappedMemoryRanges(device_, 1, &range));
}

Buffer uploadBuffer(Context& ctx, const void* bytes, VkDeviceSize sizeBytes, VkBufferUsageFlags usage,
                    const char* name, std::span<const uint32_t> sharedFamilies) {
    return uploadBuffer(ctx, sizeBytes, usage, name, [&](void* out) { std::memcpy(out, bytes, sizeBytes); },
                        sharedFamilies);
}

Buffer uploadBuffer(Context& ctx, VkDeviceSize sizeBytes, VkBufferUsageFlags usage, const char* name,
                    const std::function<void(void*)>& fill, std::span<const uint32_t> sharedFamilies) {
    Buffer buffer(ctx, sizeBytes, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::DeviceLocal, name,
                  sharedFamilies);
    if (buffer.mapped()) {
        fill(buffer.mapped());
        buffer.flush();
        return buffer;
    }
    Buffer staging(ctx, sizeBytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryKind::Upload, "staging");
    fill(staging.mapped());
    ctx.runOnce([&](VkCommandBuffer cmd) {
        VkBufferCopy copy{0, 0, sizeBytes};
        vkCmdCopyBuffer(cmd, staging.handle(), buffer.handle(), 1, &copy);
    });
    return buffer;
}

// ---- UploadArena --------------------------------------------------------------------------------------

UploadArena::UploadArena(Context& ctx, VkDeviceSize initialBytes, const char* name)
    : ctx_(ctx), name_(name),
      buffer_(ctx, std::max<VkDeviceSize>(initialBytes, 256), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryKind::Upload, name) {}

UploadArena::Slice UploadArena::allocate(VkDeviceSize bytes, VkDeviceSize alignment) {
    VkDeviceSize at = (used_ + alignment - 1) / alignment * alignment;
    if (at + bytes > buffer_.size()) {
        VkDeviceSize size = buffer_.size();
        while (size < bytes) size *= 2;
        outgrown_.push_back(std::move(buffer_));
        buffer_ = Buffer(ctx_, size * 2, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryKind::Upload, name_);
        at = 0;
    }
    used_ = at + bytes;
    return {buffer_.handle(), at, static_cast<uint8_t*>(buffer_.mapped()) + at};
}

void UploadArena::reset() {
    outgrown_.clear();
    used_ = 0;
}

// ---- Image --------------------------------------------------------------------------------------------

Image::Image(Context& ctx, const ImageDesc& desc, const char* name) : device_(ctx.device()), desc_(desc) {
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = desc.format;
    info.extent = {desc.width, desc.height, 1};
    info.mipLevels = std::max(desc.mipLevels, 1u);
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = desc.usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VK_CHECK(vkCreateImage(device_, &info, nullptr, &image_));
    if (name) ctx.setObjectName(VK_OBJECT_TYPE_IMAGE, reinterpret_cast<uint64_t>(image_), name);

    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device_, image_, &req);
    const uint32_t type = ctx.findMemoryType(req.memoryTypeBits, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    try {
        memory_ = allocateFor(ctx, device_, req, type, "image", name);
    } catch (...) {
        release();
        throw;
    }
    heap_ = ctx.memoryHeap(type);
    memoryBytes_ = req.size;
    VK_CHECK(vkBindImageMemory(device_, image_, memory_, 0));

    VkImageViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    viewInfo.image = image_;
    viewInfo.viewType = VK_IMAGE_VIEW_TYPE_2D;
    viewInfo.format = desc.format;
    viewInfo.subresourceRange = {desc.aspect, 0, info.mipLevels, 0, 1};
    VK_CHECK(vkCreateImageView(device_, &viewInfo, nullptr, &view_));
}

Image::Image(Image&& o) noexcept
    : device_(std::exchange(o.device_, VK_NULL_HANDLE)), image_(std::exchange(o.image_, VK_NULL_HANDLE)),
      view_(std::exchange(o.view_, VK_NULL_HANDLE)), memory_(std::exchange(o.memory_, VK_NULL_HANDLE)),
      desc_(o.desc_), memoryBytes_(std::exchange(o.memoryBytes_, 0)), heap_(o.heap_) {}

Image& Image::operator=(Image&& o) noexcept {
    if (this != &o) {
        release();
        device_ = std::exchange(o.device_, VK_NULL_HANDLE);
        image_ = std::exchange(o.image_, VK_NULL_HANDLE);
        view_ = std::exchange(o.view_, VK_NULL_HANDLE);
        memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
        desc_ = o.desc_;
        memoryBytes_ = std::exchange(o.memoryBytes_, 0);
        heap_ = o.heap_;
    }
    return *this;
}

Image::~Image() { release(); }

void Image::release() {
    if (view_) vkDestroyImageView(device_, view_, nullptr);
    if (image_) vkDestroyImage(device_, image_, nullptr);
    if (memory_) freeMemory(device_, memory_, heap_, memoryBytes_);
    memoryBytes_ = 0;
    view_ = VK_NULL_HANDLE;
    image_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
}

// ---- Sampler ------------------------------------------------------------------------------------------

Sampler::Sampler(Context& ctx, VkFilter filter, VkSamplerAddressMode addressU, VkSamplerAddressMode addressV,
                 float maxLod)
    : device_(ctx.device()) {
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = filter;
    info.minFilter = filter;
    info.mipmapMode = maxLod > 0.0f ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
    info.addressModeU = addressU;
    info.addressModeV = addressV;
    info.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    info.maxLod = maxLod;
    VK_CHECK(vkCreateSampler(device_, &info, nullptr, &sampler_));
}

Sampler::Sampler(Sampler&& o) noexcept
    : device_(std::exchange(o.device_, VK_NULL_HANDLE)), sampler_(std::exchange(o.sampler_, VK_NULL_HANDLE)) {}

Sampler& Sampler::operator=(Sampler&& o) noexcept {
    if (this != &o) {
        if (sampler_) vkDestroySampler(device_, sampler_, nullptr);
        device_ = std::exchange(o.device_, VK_NULL_HANDLE);
        sampler_ = std::exchange(o.sampler_, VK_NULL_HANDLE);
    }
    return *this;
}

Sampler::~Sampler() {
    if (sampler_) vkDestroySampler(device_, sampler_, nullptr);
}

// ---- barriers and copies ------------------------------------------------------------------------------

void imageBarrier(VkCommandBuffer cmd, const Image& image, const ImageTransition& t) {
    imageBarrier(cmd, image.handle(), image.desc().aspect, t);
}

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, const ImageTransition& t) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = t.srcStage;
    b.srcAccessMask = t.srcAccess;
    b.dstStageMask = t.dstStage;
    b.dstAccessMask = t.dstAccess;
    b.oldLayout = t.from;
    b.newLayout = t.to;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {aspect, 0, VK_REMAINING_MIP_LEVELS, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &b;
    vkCmdPipelineBarrier2(cmd, &dep);
}

void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
    VkMemoryBarrier2 b{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    b.srcStageMask = srcStage;
    b.srcAccessMask = srcAccess;
    b.dstStageMask = dstStage;
    b.dstAccessMask = dstAccess;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &b;
    vkCmdPipelineBarrier2(cmd, &dep);
}

void uploadImage(Context& ctx, const Image& image, const void* texels, VkDeviceSize sizeBytes) {
    Buffer staging(ctx, sizeBytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryKind::Upload, "image staging");
    std::memcpy(staging.mapped(), texels, sizeBytes);
    ctx.runOnce([&](VkCommandBuffer cmd) {
        // nothing before -> the copy writes the image
        imageBarrier(cmd, image, {VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                  VK_PIPELINE_STAGE_2_NONE, 0, VK_PIPELINE_STAGE_2_COPY_BIT,
                                  VK_ACCESS_2_TRANSFER_WRITE_BIT});
        const ImageDesc& d = image.desc();
        uint64_t texels = 0;
        for (uint32_t l = 0; l < d.mipLevels; ++l)
            texels += uint64_t(std::max(d.width >> l, 1u)) * std::max(d.height >> l, 1u);
        PRT_ASSERT(texels > 0 && sizeBytes % texels == 0, "uploadImage: the bytes are whole texels of every level");
        const VkDeviceSize texelBytes = sizeBytes / texels;
        std::vector<VkBufferImageCopy> regions(d.mipLevels);
        VkDeviceSize offset = 0;
        for (uint32_t l = 0; l < d.mipLevels; ++l) {
            VkBufferImageCopy& region = regions[l];
            region = {};
            region.bufferOffset = offset;
            region.imageSubresource = {d.aspect, l, 0, 1};
            region.imageExtent = {std::max(d.width >> l, 1u), std::max(d.height >> l, 1u), 1};
            offset += texelBytes * region.imageExtent.width * region.imageExtent.height;
        }
        vkCmdCopyBufferToImage(cmd, staging.handle(), image.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                               uint32_t(regions.size()), regions.data());
        // the copy writes the image -> shaders in any later submit sample it
        imageBarrier(cmd, image, {VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                                  VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                  VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT});
    });
}

void recordColorReadback(VkCommandBuffer cmd, VkImage image, VkExtent2D extent, const Buffer& buffer,
                         const Access& written, const Access& after) {
    imageBarrier(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT,
                 {written.layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, written.stages, written.access,
                  VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT});
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent.width, extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer.handle(), 1, &region);
    if (after.layout != VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)
        imageBarrier(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT,
                     {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, after.layout, VK_PIPELINE_STAGE_2_COPY_BIT, 0, after.stages,
                      after.access});
    memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                  VK_ACCESS_2_HOST_READ_BIT);
}

void recordColorReadback(VkCommandBuffer cmd, const Image& image, const Buffer& buffer, const Access& written,
                         const Access& after) {
    PRT_ASSERT(image.desc().aspect == VK_IMAGE_ASPECT_COLOR_BIT, "a colour image");
    recordColorReadback(cmd, image.handle(), {image.desc().width, image.desc().height}, buffer, written, after);
}

void copyImageToBuffer(VkCommandBuffer cmd, const Image& image, const Buffer& buffer) {
    VkBufferImageCopy region{};
    region.imageSubresource = {image.desc().aspect, 0, 0, 1};
    region.imageExtent = {image.desc().width, image.desc().height, 1};
    vkCmdCopyImageToBuffer(cmd, image.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer.handle(), 1, &region);
}

} // namespace vkprt::vk
