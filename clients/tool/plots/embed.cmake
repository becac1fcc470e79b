# Turns a Python script into a C++ source holding it as a string, so the tool
# needs no installed data file to run it (the plot script, the rosbag
# reader). Called with -DIN=script.py -DOUT=file.cc -DNAME=kConstantName.
file(READ ${IN} script)
get_filename_component(name ${IN} NAME)
file(WRITE ${OUT} "// Generated from ${name}; do not edit.\n"
  "namespace viwid::tool {\nextern const char ${NAME}[];\n"
  "const char ${NAME}[] = R\"viwid_embed(${script})viwid_embed\";\n}\n")
