#version 330 core
// Skeleton geometry, batched on the CPU (world-space positions, normals and colours).
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;

uniform mat4 u_viewProjection;

out vec3 v_worldPos;
out vec3 v_normal;
out vec4 v_color;

void main()
{
    v_worldPos = a_position;
    v_normal = a_normal;
    v_color = a_color;
    gl_Position = u_viewProjection * vec4(a_position, 1.0);
}
