#include "engine/backends/egl_context.h"

#include "engine/backends/gl_objects.h"

#include "engine/evaluator.h"

#include <EGL/eglext.h>

#include <vector>

namespace vantage {
namespace {

std::string egl_error_name(EGLint code) {
  switch (code) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    case EGL_BAD_CURRENT_SURFACE: return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_NATIVE_PIXMAP: return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW: return "EGL_BAD_NATIVE_WINDOW";
    case EGL_CONTEXT_LOST: return "EGL_CONTEXT_LOST";
    default: return "EGL error " + std::to_string(code);
  }
}

template <typename Function>
Function egl_extension(const char* name) {
  return reinterpret_cast<Function>(eglGetProcAddress(name));
}

bool is_software_renderer(const std::string& renderer) {
  for (const char* name : {"llvmpipe", "softpipe", "swrast", "SwiftShader"})
    if (renderer.find(name) != std::string::npos) return true;
  return false;
}

struct Attempt {
  EGLDisplay display;
  std::string platform;
};

// Creates a GL 4.5 core context on an initialised display; returns EGL_NO_CONTEXT and the reason on failure.
EGLContext create_context(EGLDisplay display, std::string& why) {
  // Device-platform displays return no config unless a pbuffer surface type is asked for.
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (!eglChooseConfig(display, config_attributes, &config, 1, &count) || count < 1) {
    why = "no pbuffer-capable OpenGL config (" + egl_error_name(eglGetError()) + ")";
    return EGL_NO_CONTEXT;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    why = "eglBindAPI(OpenGL) failed (" + egl_error_name(eglGetError()) + ")";
    return EGL_NO_CONTEXT;
  }
  // Lose the context on a GPU reset (EGL 1.5's attribute, also EGL_KHR_create_context's), so that GL calls then
  // report GL_CONTEXT_LOST and check_gl ends the run with that, rather than the context going on undefined; a
  // driver that refuses the attribute gets the plain context.
  const EGLint lose_on_reset[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                  EGL_CONTEXT_OPENGL_RESET_NOTIFICATION_STRATEGY, EGL_LOSE_CONTEXT_ON_RESET,
                                  EGL_NONE};
  const EGLint plain[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                          EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, lose_on_reset);
  if (context == EGL_NO_CONTEXT) context = eglCreateContext(display, config, EGL_NO_CONTEXT, plain);
  if (context == EGL_NO_CONTEXT) {
    why = "no OpenGL 4.5 core context (" + egl_error_name(eglGetError()) + ")";
    return EGL_NO_CONTEXT;
  }
  // Rendering goes to framebuffer objects only, so no surface is needed (EGL_KHR_surfaceless_context).
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    why = "surfaceless eglMakeCurrent failed (" + egl_error_name(eglGetError()) + ")";
    eglDestroyContext(display, context);
    return EGL_NO_CONTEXT;
  }
  return context;
}

std::vector<Attempt> candidate_displays(const EglContextOptions& options, std::string& tried) {
  std::vector<Attempt> attempts;
  auto get_platform_display = egl_extension<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  auto query_devices = egl_extension<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
  auto query_device_string = egl_extension<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
  auto query_device_attrib = egl_extension<PFNEGLQUERYDEVICEATTRIBEXTPROC>("eglQueryDeviceAttribEXT");
  if (!get_platform_display) {
    tried += "; eglGetPlatformDisplayEXT: not offered by the EGL library";
    return attempts;
  }
  EGLDeviceEXT devices[16];
  EGLint device_count = 0;
  if (query_devices && query_devices(16, devices, &device_count)) {
    for (EGLint d = 0; d < device_count; ++d) {
      EGLAttrib cuda = -1;
      const bool has_cuda = query_device_attrib && query_device_attrib(devices[d], EGL_CUDA_DEVICE_NV, &cuda);
      if (options.device) {
        // The device number follows CUDA's numbering where the driver says it, EGL's order otherwise.
        const bool chosen = has_cuda ? cuda == *options.device : d == *options.device;
        if (!chosen) continue;
      }
      const char* extensions = query_device_string ? query_device_string(devices[d], EGL_EXTENSIONS) : nullptr;
      std::string label = "EGL device " + std::to_string(d);
      if (has_cuda) label += " (CUDA " + std::to_string(cuda) + ")";
      if (extensions && std::string(extensions).find("EGL_MESA_device_software") != std::string::npos)
        label += " (software)";
      attempts.push_back({get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[d], nullptr), label});
    }
    if (options.device && attempts.empty())
      tried += "; EGL device " + std::to_string(*options.device) + ": no such device among " +
               std::to_string(device_count);
  } else {
    tried += "; EGL devices: eglQueryDevicesEXT not offered or failed";
  }
  if (!options.device)
    attempts.push_back({get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                        "Mesa surfaceless"});
  return attempts;
}

}  // namespace

EglContext::EglContext(const EglContextOptions& options) {
  std::string tried;
  for (const Attempt& attempt : candidate_displays(options, tried)) {
    std::string why;
    EGLint major = 0, minor = 0;
    if (attempt.display == EGL_NO_DISPLAY) {
      why = "no display (" + egl_error_name(eglGetError()) + ")";
    } else if (!eglInitialize(attempt.display, &major, &minor)) {
      why = "eglInitialize failed (" + egl_error_name(eglGetError()) + ")";
    } else if (EGLContext context = create_context(attempt.display, why); context != EGL_NO_CONTEXT) {
      const std::string renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
      if (options.require_gpu && is_software_renderer(renderer)) {
        why = "software renderer '" + renderer + "' refused (GPU required)";
        eglMakeCurrent(attempt.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(attempt.display, context);
      } else {
        display_ = attempt.display;
        context_ = context;
        platform_ = attempt.platform;
        renderer_ = renderer;
        vendor_ = reinterpret_cast<const char*>(glGetString(GL_VENDOR));
        version_ = reinterpret_cast<const char*>(glGetString(GL_VERSION));
        software_ = is_software_renderer(renderer_);
        return;
      }
    }
    tried += "; " + attempt.platform + ": " + why;
  }
  throw BackendUnavailable("no headless OpenGL 4.5 context could be made, tried" +
                           (tried.empty() ? std::string(" nothing") : tried.substr(1)));
}

EglContext::~EglContext() {
  if (context_ != EGL_NO_CONTEXT) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }
  // The display stays initialised: EGL displays are shared per process, and terminating one here would pull it
  // from under another evaluator's context.
}

void EglContext::make_current() const {
  if (eglGetCurrentContext() == context_) return;
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    throw std::runtime_error("eglMakeCurrent failed: " + egl_error_name(eglGetError()));
}

std::string EglContext::summary() const { return "GL " + version_ + ", " + vendor_ + " " + renderer_ + ", " + platform_; }

}  // namespace vantage
