arena_test(png_canvas_test SOURCES png_canvas_test.cpp LIBS arena::render arena::core ${OpenCV_LIBS} LABELS render)
