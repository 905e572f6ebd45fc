#include "runtime/vulkan_api.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <string>

#include "runtime/error.h"

namespace pvn3d::vkfn {

#define PVN3D_VK_DEFINE(name) PFN_##name name = nullptr;
PVN3D_VK_DEFINE(vkGetInstanceProcAddr)
PVN3D_VK_GLOBAL_FUNCTIONS(PVN3D_VK_DEFINE)
PVN3D_VK_INSTANCE_FUNCTIONS(PVN3D_VK_DEFINE)
PVN3D_VK_OPTIONAL_INSTANCE_FUNCTIONS(PVN3D_VK_DEFINE)
#undef PVN3D_VK_DEFINE

namespace {

std::once_flag loader_once;
std::string loader_error;
std::once_flag instance_once;
std::string instance_error;

void open_loader() {
  // The handle is never closed: function pointers stay valid for the life of the process.
  // PVN3D_VULKAN_LOADER names another loader (an application's bundled one, or a test's).
  const char* custom = std::getenv("PVN3D_VULKAN_LOADER");
  void* lib = nullptr;
  if (custom != nullptr && *custom != '\0') {
    lib = dlopen(custom, RTLD_NOW | RTLD_LOCAL);
  } else {
    lib = dlopen("libvulkan.so.1", RTLD_NOW | RTLD_LOCAL);
    if (lib == nullptr) lib = dlopen("libvulkan.so", RTLD_NOW | RTLD_LOCAL);
  }
  if (lib == nullptr) {
    const char* why = dlerror();
    loader_error = std::string("no Vulkan loader: could not open ") +
                   (custom && *custom ? custom : "libvulkan.so.1") + " (" +
                   (why ? why : "unknown reason") +
                   "); install the Debian packages libvulkan1 and mesa-vulkan-drivers "
                   "(or your GPU vendor's Vulkan driver)";
    return;
  }
  vkGetInstanceProcAddr =
      reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(lib, "vkGetInstanceProcAddr"));
  if (vkGetInstanceProcAddr == nullptr) {
    loader_error = "the Vulkan loader libvulkan.so.1 has no vkGetInstanceProcAddr";
    return;
  }
#define PVN3D_VK_LOAD_GLOBAL(name) \
  name = reinterpret_cast<PFN_##name>(vkGetInstanceProcAddr(nullptr, #name));
  PVN3D_VK_GLOBAL_FUNCTIONS(PVN3D_VK_LOAD_GLOBAL)
#undef PVN3D_VK_LOAD_GLOBAL
  if (vkCreateInstance == nullptr || vkEnumerateInstanceExtensionProperties == nullptr ||
      vkEnumerateInstanceLayerProperties == nullptr) {
    loader_error = "the Vulkan loader libvulkan.so.1 lacks vkCreateInstance";
  }
}

}  // namespace

void load_loader() {
  std::call_once(loader_once, open_loader);
  if (!loader_error.empty()) throw Error(loader_error);
}

void load_instance_functions(VkInstance instance) {
  std::call_once(instance_once, [instance] {
    std::string missing;
#define PVN3D_VK_LOAD_INSTANCE(name)                                           \
  name = reinterpret_cast<PFN_##name>(vkGetInstanceProcAddr(instance, #name)); \
  if (name == nullptr) missing += std::string(missing.empty() ? "" : ", ") + #name;
    PVN3D_VK_INSTANCE_FUNCTIONS(PVN3D_VK_LOAD_INSTANCE)
#undef PVN3D_VK_LOAD_INSTANCE
#define PVN3D_VK_LOAD_OPTIONAL(name) \
  name = reinterpret_cast<PFN_##name>(vkGetInstanceProcAddr(instance, #name));
    PVN3D_VK_OPTIONAL_INSTANCE_FUNCTIONS(PVN3D_VK_LOAD_OPTIONAL)
#undef PVN3D_VK_LOAD_OPTIONAL
    if (!missing.empty()) {
      instance_error = "the Vulkan loader does not provide: " + missing +
                       " (a Vulkan 1.2 loader is needed: install libvulkan1)";
    }
  });
  if (!instance_error.empty()) throw Error(instance_error);
}

}  // namespace pvn3d::vkfn
