# build_id.cmake — the image's build id: a hash of the firmware sources, the same for both build paths.
#
# id = first 8 hex digits of SHA-256 over the lines "<path> <sha256 of file>\n", paths relative
# to the repository root with '/' and sorted, for firmware/core/**/*.{h,cpp},
# firmware/avr/*.{h,cpp,S} and firmware/boards/*.h. tools/cmake/pio_build_id.py computes the same
# for PlatformIO builds. Both roles of one tree get the same id; HELLO reports the role apart.

# synhand_build_id(<repository root> <out id "0x........"> <out list of the hashed files>)
function(synhand_build_id root out_id out_files)
  file(GLOB_RECURSE files RELATIVE "${root}"
    "${root}/firmware/core/*.h" "${root}/firmware/core/*.cpp"
    "${root}/firmware/avr/*.h" "${root}/firmware/avr/*.cpp" "${root}/firmware/avr/*.S"
    "${root}/firmware/boards/*.h")
  # GLOB_RECURSE on avr/ would also find deeper folders; the image takes avr/*.cpp and *.S only.
  list(FILTER files EXCLUDE REGEX "^firmware/(avr|boards)/.*/")
  list(SORT files)
  set(manifest "")
  set(abs "")
  foreach(f IN LISTS files)
    file(SHA256 "${root}/${f}" h)
    string(APPEND manifest "${f} ${h}\n")
    list(APPEND abs "${root}/${f}")
  endforeach()
  string(SHA256 digest "${manifest}")
  string(SUBSTRING "${digest}" 0 8 id)
  set(${out_id} "0x${id}" PARENT_SCOPE)
  set(${out_files} "${abs}" PARENT_SCOPE)
endfunction()
