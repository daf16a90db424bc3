in vec3 position;
uniform mat4 uMVP;
void main() { gl_Position = uMVP * vec4(position, 1.0); }
