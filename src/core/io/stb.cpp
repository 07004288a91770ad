// The one translation unit that compiles stb_image and stb_image_write (settings in stb.h).
// Nothing in the program calls stbi_set_flip_vertically_on_load: rows are top to bottom.
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include "core/io/stb.h"
