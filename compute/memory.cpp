#include "compute/memory.h"

#include <algorithm>

#include "compute/context.h"

namespace emovae::compute {
namespace {

constexpr VkMemoryPropertyFlags kHostVisible = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
constexpr VkMemoryPropertyFlags kMappable = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
constexpr VkMemoryPropertyFlags kDeviceLocal = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
constexpr VkMemoryPropertyFlags kCached = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;

VkDeviceSize align_up(VkDeviceSize v, VkDeviceSize a) { return (v + a - 1) / a * a; }

std::string mib(VkDeviceSize bytes) { return std::to_string((bytes + (1 << 19)) >> 20) + " MiB"; }

}  // namespace

const char* to_string(MemoryUse use) {
  switch (use) {
    case MemoryUse::Device: return "device";
    case MemoryUse::Upload: return "upload staging";
    case MemoryUse::Readback: return "readback";
  }
  return "?";
}

MemoryPool::MemoryPool(const Context& context) : context_(context) {}

MemoryPool::~MemoryPool() {
  for (Block& b : blocks_)
    if (b.memory) vk::vkFreeMemory(context_.device(), b.memory, nullptr);
}

bool MemoryPool::device_memory_mappable() const {
  if (context_.imitates_discrete_gpu()) return false;
  auto types = candidate_types(~0u, MemoryUse::Device);
  return !types.empty() && maps(types.front(), MemoryUse::Device);
}

bool MemoryPool::maps(uint32_t type, MemoryUse use) const {
  const VkMemoryPropertyFlags flags = context_.memory_properties().memoryTypes[type].propertyFlags;
  if ((flags & kMappable) != kMappable) return false;
  return use != MemoryUse::Device || !context_.imitates_discrete_gpu();
}

// Ranks the allowed types for a use (lower is better), then larger heaps first.
std::vector<uint32_t> MemoryPool::candidate_types(uint32_t type_bits, MemoryUse use) const {
  const auto& props = context_.memory_properties();
  const bool discrete = context_.info().type == "discrete GPU" || context_.imitates_discrete_gpu();
  auto rank = [&](VkMemoryPropertyFlags f) -> int {
    const bool local = f & kDeviceLocal, visible = f & kHostVisible, mappable = (f & kMappable) == kMappable;
    switch (use) {
      case MemoryUse::Device:
        if (discrete) return local && !visible ? 0 : local ? 1 : 2;
        return local && mappable ? 0 : local ? 1 : 2;  // shared memory: map it, no copies
      case MemoryUse::Upload:
        if (!mappable) return -1;
        return discrete && local ? 1 : 0;  // system memory, not the small BAR heap
      case MemoryUse::Readback:
        if (!mappable) return -1;
        return (f & kCached ? 0 : 2) + (discrete && local ? 1 : 0);
    }
    return -1;
  };
  std::vector<uint32_t> types;
  for (uint32_t i = 0; i < props.memoryTypeCount; ++i)
    if ((type_bits >> i & 1) && rank(props.memoryTypes[i].propertyFlags) >= 0) types.push_back(i);
  std::stable_sort(types.begin(), types.end(), [&](uint32_t a, uint32_t b) {
    int ra = rank(props.memoryTypes[a].propertyFlags), rb = rank(props.memoryTypes[b].propertyFlags);
    if (ra != rb) return ra < rb;
    return props.memoryHeaps[props.memoryTypes[a].heapIndex].size > props.memoryHeaps[props.memoryTypes[b].heapIndex].size;
  });
  return types;
}

VkResult MemoryPool::new_block(uint32_t type, VkDeviceSize size, bool mappable, bool dedicated, size_t& index) {
  VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  info.allocationSize = size;
  info.memoryTypeIndex = type;
  Block block;
  VkResult result = vk::vkAllocateMemory(context_.device(), &info, nullptr, &block.memory);
  if (result != VK_SUCCESS) return result;
  if (mappable) {
    result = vk::vkMapMemory(context_.device(), block.memory, 0, VK_WHOLE_SIZE, 0, &block.mapped);
    if (result != VK_SUCCESS) {
      vk::vkFreeMemory(context_.device(), block.memory, nullptr);
      return result;
    }
  }
  block.size = size;
  block.type = type;
  block.mappable = mappable;
  block.dedicated = dedicated;
  block.free = {{0, size}};
  index = blocks_.size();
  for (size_t i = 0; i < blocks_.size(); ++i)
    if (!blocks_[i].memory) index = i;  // reuse the slot of a freed dedicated block
  if (index == blocks_.size()) blocks_.push_back(std::move(block));
  else blocks_[index] = std::move(block);
  return VK_SUCCESS;
}

bool MemoryPool::place(Block& block, VkDeviceSize size, VkDeviceSize alignment, Allocation& out, size_t index) {
  for (size_t i = 0; i < block.free.size(); ++i) {
    Range& r = block.free[i];
    const VkDeviceSize start = align_up(r.offset, alignment);
    if (start + size > r.offset + r.size) continue;
    out.memory = block.memory;
    out.offset = start;
    out.size = size;
    out.type = block.type;
    out.block = index;
    out.mapped = block.mapped ? static_cast<char*>(block.mapped) + start : nullptr;
    // Split the free range around [start, start + size).
    const Range before{r.offset, start - r.offset}, after{start + size, r.offset + r.size - start - size};
    block.free.erase(block.free.begin() + i);
    if (after.size) block.free.insert(block.free.begin() + i, after);
    if (before.size) block.free.insert(block.free.begin() + i, before);
    return true;
  }
  return false;
}

Allocation MemoryPool::allocate(const VkMemoryRequirements& req, MemoryUse use) {
  const auto types = candidate_types(req.memoryTypeBits, use);
  const VkDeviceSize alignment = std::max<VkDeviceSize>(req.alignment, 16);
  const VkDeviceSize size = align_up(req.size, alignment);
  const bool dedicated = size > kBlockBytes / 4;  // big tensors get memory of their own
  std::string tried;
  for (uint32_t type : types) {
    const bool mappable = maps(type, use);
    Allocation out;
    if (!dedicated)
      for (size_t i = 0; i < blocks_.size(); ++i)
        if (blocks_[i].memory && !blocks_[i].dedicated && blocks_[i].type == type &&
            blocks_[i].mappable == mappable && place(blocks_[i], size, alignment, out, i))
          return out;
    size_t index = 0;
    VkResult result = new_block(type, dedicated ? size : kBlockBytes, mappable, dedicated, index);
    if (result == VK_SUCCESS && place(blocks_[index], size, alignment, out, index)) return out;
    const auto& props = context_.memory_properties();
    tried += "\n  type " + std::to_string(type) + " (heap " + std::to_string(props.memoryTypes[type].heapIndex) +
             " of " + mib(props.memoryHeaps[props.memoryTypes[type].heapIndex].size) + "): " + result_name(result);
  }
  if (types.empty()) tried = " (the device offers no memory type for this use)";
  throw Error("allocating " + std::to_string(req.size) + " bytes of " + to_string(use) + " memory failed on every memory type" + tried);
}

void MemoryPool::free(const Allocation& a) {
  if (!a.memory) return;
  Block& block = blocks_.at(a.block);
  if (block.dedicated) {
    vk::vkFreeMemory(context_.device(), block.memory, nullptr);
    block = Block{};
    return;
  }
  auto& ranges = block.free;
  auto at = std::lower_bound(ranges.begin(), ranges.end(), a.offset,
                             [](const Range& r, VkDeviceSize offset) { return r.offset < offset; });
  at = ranges.insert(at, Range{a.offset, a.size});
  if (at + 1 != ranges.end() && at->offset + at->size == (at + 1)->offset) {  // merge with the next
    at->size += (at + 1)->size;
    ranges.erase(at + 1);
  }
  if (at != ranges.begin() && (at - 1)->offset + (at - 1)->size == at->offset) {  // and the previous
    (at - 1)->size += at->size;
    ranges.erase(at);
  }
}

VkDeviceSize MemoryPool::reserved_bytes() const {
  VkDeviceSize total = 0;
  for (const Block& b : blocks_) total += b.memory ? b.size : 0;
  return total;
}

}  // namespace emovae::compute
