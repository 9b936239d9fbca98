#version 330 core
// Soft contact shadow: one ground quad per bone (or joint) around its projection on the floor.
layout(location = 0) in vec2 a_xz;        // quad corner on the floor
layout(location = 1) in vec4 a_segment;   // ax, az, bx, bz: the bone's projection
layout(location = 2) in vec2 a_shape;     // radius, strength

uniform mat4 u_viewProjection;
uniform float u_groundY;

out vec2 v_xz;
flat out vec4 v_segment;
flat out vec2 v_shape;

void main()
{
    v_xz = a_xz;
    v_segment = a_segment;
    v_shape = a_shape;
    gl_Position = u_viewProjection * vec4(a_xz.x, u_groundY, a_xz.y, 1.0);
}
