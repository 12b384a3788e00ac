# The docs/ guard: run outputs belong in one compact file per table (docs/data/), not in the tree.
#   cmake -DDOCS=path/to/docs -P docs_size.cmake
# Fails when docs/ holds more files or bytes than the limits below, or docs/data/ more bytes.
set(max_files 60)
set(max_bytes 3000000)       # the whole of docs/, images included
set(max_data_bytes 1000000)  # docs/data/: the rows behind the current tables
file(GLOB_RECURSE files LIST_DIRECTORIES false "${DOCS}/*")
set(bytes 0)
set(data_bytes 0)
foreach(f IN LISTS files)
  file(SIZE "${f}" size)
  math(EXPR bytes "${bytes} + ${size}")
  if(f MATCHES "^${DOCS}/data/")
    math(EXPR data_bytes "${data_bytes} + ${size}")
  endif()
endforeach()
list(LENGTH files count)
message(STATUS "docs/: ${count} files, ${bytes} bytes (docs/data/: ${data_bytes} bytes)")
if(count GREATER max_files)
  message(FATAL_ERROR "docs/ holds ${count} files, over the limit of ${max_files}: keep run outputs out of the tree")
endif()
if(bytes GREATER max_bytes)
  message(FATAL_ERROR "docs/ holds ${bytes} bytes, over the limit of ${max_bytes}: keep run outputs out of the tree")
endif()
if(data_bytes GREATER max_data_bytes)
  message(FATAL_ERROR "docs/data/ holds ${data_bytes} bytes, over the limit of ${max_data_bytes}: one compact row per flight")
endif()
