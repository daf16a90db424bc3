// The line pass's cover: a convex polygon given in target pixels (the
// model's projected convex hull grown by the lines' reach), drawn as a
// triangle fan, so the full-screen pass runs only where a line can be.
in vec2 aPixel;
uniform vec2 uTargetSize;

void main() {
    gl_Position = vec4(aPixel / uTargetSize * 2.0 - 1.0, 0.0, 1.0);
}
