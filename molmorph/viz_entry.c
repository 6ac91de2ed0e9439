/* The plugin's only export: its command table (see viz_commands.h). */
#include "molmorph/viz_commands.h"

const mm_cli_viz_table *mm_viz_plugin(void)
{
    static const mm_cli_viz_table table = {MM_CLI_VIZ_ABI,        mm_cli_viz_cmd_render, mm_cli_viz_help_render,
                                       mm_cli_viz_cmd_view,   mm_cli_viz_help_view,  mm_cli_viz_cmd_plot,
                                       mm_cli_viz_help_plot,  mm_cli_viz_plot_report};
    return &table;
}
