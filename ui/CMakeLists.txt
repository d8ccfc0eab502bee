# The ImGui renderer and workbench (rendering issue).
