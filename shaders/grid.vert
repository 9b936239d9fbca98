#version 330 core
// Ground grid lines; a_line.w = 1 for major lines.
layout(location = 0) in vec4 a_line;

uniform mat4 u_viewProjection;
out vec3 v_worldPos;
out float v_major;

void main()
{
    v_worldPos = a_line.xyz;
    v_major = a_line.w;
    gl_Position = u_viewProjection * vec4(a_line.xyz, 1.0);
}
