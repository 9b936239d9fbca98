#version 330 core
// A full-screen triangle with no vertex buffer: the vertical background gradient.
out float v_y;
void main()
{
    vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
    v_y = 0.5 * (p.y + 1.0);
    gl_Position = vec4(p, 0.999, 1.0);
}
