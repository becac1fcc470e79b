# Turns the plot script into a C++ source holding it as a string, so the tool
# needs no installed data file to draw plots. Called with -DIN=... -DOUT=...
file(READ ${IN} script)
file(WRITE ${OUT} "// Generated from clients/tool/plots/viwid_plots.py; do not edit.\n"
  "namespace viwid::tool {\nextern const char kPlotScript[];\n"
  "const char kPlotScript[] = R\"viwid_plot(${script})viwid_plot\";\n}\n")
