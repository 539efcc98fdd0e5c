// Linked with one layer's whole archive and nothing but the dependencies the
// layer declares (tests/CMakeLists.txt): every symbol the layer uses must
// resolve, or the build fails naming it.
int main() { return 0; }
