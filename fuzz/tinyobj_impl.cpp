// tinyobjloader's implementation, compiled with the fuzzing instrumentation
// so that libFuzzer sees coverage inside the OBJ parser. Its definitions take
// precedence over the system libtinyobjloader.so the library links to (same
// header, same version: Debian's libtinyobjloader-dev).
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
