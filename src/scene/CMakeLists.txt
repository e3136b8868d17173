# scene: OpenGL's lighting state as a scene (JSON in and out, validation)
# and the automatic light rig that frames a mesh.
target_sources(litbake PRIVATE
  scene.cpp
  rig.cpp)
