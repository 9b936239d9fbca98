#version 330 core
// Soft contact shadow: one ground quad per bone (or joint) around its projection on the floor.
layout(location = 0) in vec2 a_corner;    // (-1..1, -1..1)
layout(location = 1) in vec4 a_segment;   // ax, az, bx, bz
layout(location = 2) in vec2 a_shape;     // radius, strength

uniform mat4 u_viewProjection;
uniform float u_groundY;

out vec2 v_xz;
flat out vec4 v_segment;
flat out vec2 v_shape;

void main()
{
    vec2 a = a_segment.xy;
    vec2 b = a_segment.zw;
    vec2 axis = b - a;
    float len = length(axis);
    vec2 dir = len > 1e-6 ? axis / len : vec2(1.0, 0.0);
    vec2 side = vec2(-dir.y, dir.x);
    float r = a_shape.x;
    vec2 mid = 0.5 * (a + b);
    vec2 xz = mid + dir * a_corner.x * (0.5 * len + r) + side * a_corner.y * r;
    v_xz = xz;
    v_segment = a_segment;
    v_shape = a_shape;
    gl_Position = u_viewProjection * vec4(xz.x, u_groundY, xz.y, 1.0);
}
