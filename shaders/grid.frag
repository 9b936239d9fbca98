#version 330 core
// Lines fade out with distance from the centre of the motion, so the floor has no hard edge.
in vec3 v_worldPos;
in float v_major;

uniform vec4 u_minorColor;
uniform vec4 u_majorColor;
uniform vec3 u_center;
uniform float u_fadeStart;
uniform float u_fadeEnd;

out vec4 fragColor;

void main()
{
    float d = length(v_worldPos.xz - u_center.xz);
    float fade = 1.0 - smoothstep(u_fadeStart, u_fadeEnd, d);
    vec4 c = v_major > 0.5 ? u_majorColor : u_minorColor;
    fragColor = vec4(c.rgb, c.a * fade);
}
