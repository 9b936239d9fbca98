#version 330 core
// Instanced skeleton geometry. One instance = one tapered cylinder (bone) or one sphere (joint):
// a_start.xyz/a_start.w = first end and its radius, a_end = second end and radius.
layout(location = 0) in vec3 a_position;  // unit mesh: cylinder (cos, t, sin) or unit sphere
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_start;
layout(location = 3) in vec4 a_end;
layout(location = 4) in vec4 a_color;

uniform mat4 u_viewProjection;
uniform int u_sphere;        // 1: sphere mesh centred at a_start, radius a_start.w

out vec3 v_worldPos;
out vec3 v_normal;
out vec4 v_color;

void main()
{
    vec3 pos;
    vec3 nrm;
    if (u_sphere == 1) {
        pos = a_start.xyz + a_start.w * a_position;
        nrm = a_normal;
    } else {
        vec3 axis = a_end.xyz - a_start.xyz;
        float len = max(length(axis), 1e-6);
        vec3 dir = axis / len;
        // Any vector not parallel to the bone gives the cross-section basis.
        vec3 helper = abs(dir.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
        vec3 u = normalize(cross(dir, helper));
        vec3 w = cross(dir, u);
        float t = a_position.y;
        float r = mix(a_start.w, a_end.w, t);
        vec3 radial = a_position.x * u + a_position.z * w;
        pos = a_start.xyz + axis * t + r * radial;
        // Tapered: tilt the normal toward the thin end.
        nrm = normalize(radial + dir * (a_start.w - a_end.w) / len);
    }
    v_worldPos = pos;
    v_normal = nrm;
    v_color = a_color;
    gl_Position = u_viewProjection * vec4(pos, 1.0);
}
