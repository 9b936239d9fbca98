#version 330 core
in float v_y;
uniform vec3 u_top;
uniform vec3 u_bottom;
out vec4 fragColor;
void main()
{
    fragColor = vec4(mix(u_bottom, u_top, clamp(v_y, 0.0, 1.0)), 1.0);
}
