# Every dependency comes from a Debian 12 package (scripts/install-deps.sh installs them).
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(OpenEXR 3 REQUIRED)
find_package(JPEG REQUIRED)  # libjpeg-turbo: whether a JPEG's scan data is complete
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2 REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(embree 3 REQUIRED)
# Wavefront OBJ reading for imported room meshes (libtinyobjloader-dev's CMake config; the
# _double target, so coordinates written with 17 digits read back exactly).
find_package(tinyobjloader REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
# Dear ImGui 1.86 from libimgui-dev: static, with the GLFW and OpenGL3 back-ends; needs libstb.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
