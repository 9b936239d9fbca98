#version 330 core
// Soft studio lighting: a key light from above the camera, a cool fill, a hemisphere ambient
// (sky above, ground bounce below) and a rim term so silhouettes read on dark backgrounds.
in vec3 v_worldPos;
in vec3 v_normal;
in vec4 v_color;

uniform vec3 u_eye;
uniform vec3 u_keyDir;     // towards the light, world space
uniform vec3 u_fillDir;
uniform float u_alphaScale;

out vec4 fragColor;

void main()
{
    vec3 n = normalize(v_normal);
    vec3 v = normalize(u_eye - v_worldPos);
    if (dot(n, v) < 0.0)
        n = -n;
    float key = max(dot(n, u_keyDir), 0.0);
    float fill = max(dot(n, u_fillDir), 0.0);
    float hemi = 0.5 + 0.5 * n.y;
    vec3 h = normalize(u_keyDir + v);
    float spec = pow(max(dot(n, h), 0.0), 48.0) * 0.35;
    float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.25;
    vec3 base = v_color.rgb;
    vec3 color = base * (0.30 * hemi + 0.08 + 0.72 * key + 0.22 * fill) + vec3(spec + rim);
    fragColor = vec4(color, v_color.a * u_alphaScale);
}
