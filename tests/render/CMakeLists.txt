semexp_test(test_render SOURCES renderer_test.cc figures_test.cc plots_test.cc
            LIBS semexp_render semexp_world semexp_stage_render semexp_plot semexp_db)
