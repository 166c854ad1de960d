#include "engine/backends/gl_objects.h"

#include <stdexcept>
#include <vector>

namespace vantage {

GlBuffer create_buffer() {
  GLuint id = 0;
  glCreateBuffers(1, &id);
  return GlBuffer(id);
}
GlTexture create_texture(GLenum target) {
  GLuint id = 0;
  glCreateTextures(target, 1, &id);
  return GlTexture(id);
}
GlFramebuffer create_framebuffer() {
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  return GlFramebuffer(id);
}
GlRenderbuffer create_renderbuffer() {
  GLuint id = 0;
  glCreateRenderbuffers(1, &id);
  return GlRenderbuffer(id);
}
GlVertexArray create_vertex_array() {
  GLuint id = 0;
  glCreateVertexArrays(1, &id);
  return GlVertexArray(id);
}

namespace {

// A shader name must exist: a missing one is a build mistake (a file not under shaders/), not bad input.
std::string_view shader_source(std::string_view name, std::string_view included_by = {}) {
  const std::string_view source = embedded_shader(name);
  if (source.empty())
    throw std::logic_error("no embedded shader named '" + std::string(name) + "'" +
                           (included_by.empty() ? "" : " (included by " + std::string(included_by) + ")"));
  return source;
}

// GLSL has no #include: lines `#include "file.glsl"` are replaced by that embedded shader (one level), followed
// by a #line directive so that the driver's log still gives line numbers of the including file.
std::string expand_includes(std::string_view name, std::string_view source) {
  std::string text;
  int line_number = 0;
  for (std::size_t start = 0; start < source.size();) {
    std::size_t end = source.find('\n', start);
    if (end == std::string_view::npos) end = source.size();
    const std::string_view line = source.substr(start, end - start);
    ++line_number;
    constexpr std::string_view kInclude = "#include \"";
    if (line.substr(0, kInclude.size()) == kInclude && line.find('"', kInclude.size()) != std::string_view::npos) {
      const std::string_view included = line.substr(kInclude.size(), line.find('"', kInclude.size()) - kInclude.size());
      text.append(shader_source(included, name)).append("\n#line ").append(std::to_string(line_number + 1));
    } else {
      text.append(line);
    }
    text.push_back('\n');
    start = end + 1;
  }
  return text;
}

std::string source_with_defines(const ShaderStage& stage) {
  std::string text = expand_includes(stage.name, shader_source(stage.name));
  if (stage.defines.empty()) return text;
  const std::size_t version_end = text.find('\n');
  if (text.rfind("#version", 0) != 0 || version_end == std::string::npos)
    throw std::logic_error("shader '" + std::string(stage.name) + "' must begin with a #version line");
  return text.substr(0, version_end + 1) + stage.defines + "\n#line 2\n" + text.substr(version_end + 1);
}

}  // namespace

GlProgram build_program(std::initializer_list<ShaderStage> stages) {
  GlProgram program(glCreateProgram());
  std::vector<GLuint> shaders;
  std::string names;
  auto release = [&] {
    for (GLuint shader : shaders) glDeleteShader(shader);
  };
  for (const ShaderStage& stage : stages) {
    names += (names.empty() ? "" : " + ") + std::string(stage.name);
    const std::string text = source_with_defines(stage);
    const char* source = text.c_str();
    const GLuint shader = glCreateShader(stage.type);
    shaders.push_back(shader);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      GLint length = 0;
      glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
      std::string log(std::size_t(std::max(length, 1)), '\0');
      glGetShaderInfoLog(shader, length, nullptr, log.data());
      release();
      throw std::runtime_error("shader " + std::string(stage.name) + " failed to compile:\n" + log);
    }
    glAttachShader(program.id(), shader);
  }
  glLinkProgram(program.id());
  release();
  GLint ok = 0;
  glGetProgramiv(program.id(), GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    glGetProgramiv(program.id(), GL_INFO_LOG_LENGTH, &length);
    std::string log(std::size_t(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program.id(), length, nullptr, log.data());
    throw std::runtime_error("program " + names + " failed to link:\n" + log);
  }
  return program;
}

std::string gl_error_name(GLenum error) {
  switch (error) {
    case GL_NO_ERROR: return "GL_NO_ERROR";
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
    case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
    case GL_CONTEXT_LOST: return "GL_CONTEXT_LOST";
  }
  return "GL error " + std::to_string(error);
}

void check_gl(const char* what) {
  const GLenum error = glGetError();
  if (error == GL_NO_ERROR) return;
  std::string message = "OpenGL error " + gl_error_name(error) + " in " + what;
  if (error == GL_OUT_OF_MEMORY) message += " (the GPU or its driver ran out of memory)";
  if (error == GL_CONTEXT_LOST)
    message += " (the context was lost to a GPU reset; nothing it held can be used, so the run stops here)";
  throw std::runtime_error(message);
}

}  // namespace vantage
