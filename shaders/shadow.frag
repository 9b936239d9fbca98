#version 330 core
in vec2 v_xz;
flat in vec4 v_segment;
flat in vec2 v_shape;

uniform vec3 u_shadowColor;
out vec4 fragColor;

void main()
{
    vec2 a = v_segment.xy;
    vec2 b = v_segment.zw;
    vec2 ab = b - a;
    float t = clamp(dot(v_xz - a, ab) / max(dot(ab, ab), 1e-12), 0.0, 1.0);
    float d = length(v_xz - (a + t * ab)) / v_shape.x;
    float k = 1.0 - smoothstep(0.0, 1.0, d);
    fragColor = vec4(u_shadowColor, v_shape.y * k * k);
}
