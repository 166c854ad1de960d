// The GL side's math types: GLM, whose types mirror GLSL's (glm::vec4 is a GLSL vec4 in std140/std430, glm::mat3
// is column-major like GLSL's mat3), for everything the GL backends hand to OpenGL: uniforms, storage-block structs
// and vertices. The engine computes in Eigen (double); this file is the one place where its values become GLM,
// each float a plain cast of the double, so that the shaders see exactly the values a hand-written conversion
// would give them.
//
// Needs a current GL context only for set_uniform.
#pragma once

#include "engine/backends/gl_objects.h"
#include "engine/camera.h"

#include <Eigen/Core>
#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace vantage {

// --- Eigen → GLM ---

inline glm::vec3 to_glm(const Eigen::Vector3d& v) { return {float(v.x()), float(v.y()), float(v.z())}; }
inline glm::ivec3 to_glm(const Eigen::Vector3i& v) { return {v.x(), v.y(), v.z()}; }
inline glm::mat3 to_glm(const Eigen::Matrix3d& m) {
  glm::mat3 result;
  for (int column = 0; column < 3; ++column)
    for (int row = 0; row < 3; ++row) result[column][row] = float(m(row, column));  // GLM indexes [column][row]
  return result;
}

// A camera's (fx, fy, cx, cy), the `intrinsics` uniform of the GL shaders.
inline glm::vec4 intrinsics(const Camera& camera) {
  return {float(camera.fx), float(camera.fy), float(camera.cx), float(camera.cy)};
}

// --- uniforms (glProgramUniform*, no program bound needed) ---

inline void set_uniform(GLuint program, GLint location, float value) { glProgramUniform1f(program, location, value); }
inline void set_uniform(GLuint program, GLint location, GLint value) { glProgramUniform1i(program, location, value); }
inline void set_uniform(GLuint program, GLint location, GLuint value) { glProgramUniform1ui(program, location, value); }
inline void set_uniform(GLuint program, GLint location, const glm::vec2& value) {
  glProgramUniform2fv(program, location, 1, glm::value_ptr(value));
}
inline void set_uniform(GLuint program, GLint location, const glm::vec3& value) {
  glProgramUniform3fv(program, location, 1, glm::value_ptr(value));
}
inline void set_uniform(GLuint program, GLint location, const glm::vec4& value) {
  glProgramUniform4fv(program, location, 1, glm::value_ptr(value));
}
inline void set_uniform(GLuint program, GLint location, const glm::ivec2& value) {
  glProgramUniform2iv(program, location, 1, glm::value_ptr(value));
}
inline void set_uniform(GLuint program, GLint location, const glm::ivec3& value) {
  glProgramUniform3iv(program, location, 1, glm::value_ptr(value));
}
inline void set_uniform(GLuint program, GLint location, const glm::mat3& value) {
  glProgramUniformMatrix3fv(program, location, 1, GL_FALSE, glm::value_ptr(value));
}
// By name, for uniforms set once per draw or dispatch.
template <typename T>
void set_uniform(const GlProgram& program, const char* name, const T& value) {
  set_uniform(program.id(), glGetUniformLocation(program.id(), name), value);
}

}  // namespace vantage
