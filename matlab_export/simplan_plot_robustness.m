function simplan_plot_robustness(csv, png)
%SIMPLAN_PLOT_ROBUSTNESS  Success of a planned motion against each perturbed quantity.
%   SIMPLAN_PLOT_ROBUSTNESS(CSV) reads robustness.csv of simplan robustness (one row per world:
%   world 0 the nominal robot, then the fresh perturbed worlds) and draws one panel per perturbed
%   quantity: the world's value of it across, its goal error up (the larger of the root's end
%   distance and rotation from the goal as fractions of their soft limits, log scale; above the
%   dashed 1 it missed the goal), green circles for worlds that reached the goal, red crosses for
%   the others, the nominal world as a black diamond. Per-joint encoder offsets share one panel,
%   their largest magnitude in each world. A quantity whose crosses gather at one end of its range
%   is one the motion is sensitive to.
%   SIMPLAN_PLOT_ROBUSTNESS(CSV, PNG) saves PNG; headless without PNG it saves robustness.png.
if nargin < 2, png = ''; end
fid = fopen(csv, 'r');
if fid < 0, error('simplan:robustness', '%s: cannot open', csv); end
header = strsplit(strtrim(fgetl(fid)), ',');
rows = {};
while true
  line = fgetl(fid);
  if ~ischar(line), break; end
  if isempty(strtrim(line)), continue; end
  rows{end + 1} = strsplit(strtrim(line), ','); %#ok<AGROW>
end
fclose(fid);
n = numel(rows);
col = @(name) find(strcmp(header, name), 1);
num = @(c) cellfun(@(r) str2double(r{c}), rows);
reached = num(col('reached')) > 0;
err = max(num(col('goal_error')), 1e-3);
first = col('carry_start_anchors') + 1;
% Panels: each quantity, the joint offsets folded into one, then the contact law and start anchors.
labels = {};
values = {};
offsets = [];
for c = first:numel(header)
  x = num(c);
  if strncmp(header{c}, 'joint_offset.', 13)
    offsets = [offsets; abs(x)]; %#ok<AGROW>
  else
    labels{end + 1} = header{c}; %#ok<AGROW>
    values{end + 1} = x; %#ok<AGROW>
  end
end
if ~isempty(offsets)
  labels{end + 1} = 'joint offsets, max |.|';
  values{end + 1} = max(offsets, [], 1);
end
labels{end + 1} = 'anchors: 0 reset, 1 drag';
values{end + 1} = double(cellfun(@(r) strcmp(r{col('anchor')}, 'drag'), rows));
labels{end + 1} = 'start anchors carried';
values{end + 1} = num(col('carry_start_anchors'));
q = numel(labels);
cols = min(6, ceil(sqrt(q)));
r = ceil(q / cols);
f = simplan_new_figure(260 * cols, 210 * r + 50, png);
for k = 1:q
  subplot(r, cols, k);
  x = values{k};
  semilogy(x(~reached), err(~reached), 'x', 'Color', [0.85 0.2 0.2], 'MarkerSize', 7, 'LineWidth', 1.5); hold on;
  semilogy(x(reached), err(reached), 'o', 'Color', [0.2 0.65 0.3], 'MarkerSize', 5);
  semilogy(x(1), err(1), 'd', 'Color', [0 0 0], 'MarkerSize', 8, 'LineWidth', 2);
  lo = min(x); hi = max(x);
  if hi <= lo, lo = lo - 0.5; hi = hi + 0.5; end
  semilogy([lo hi], [1 1], '--', 'Color', [0.5 0.5 0.5]);
  hold off;
  xlim([lo hi]);
  ylim([min(0.01, min(err)) max(10, max(err))]);
  set(gca, 'XTick', [lo (lo + hi) / 2 hi], 'XTickLabel', arrayfun(@(v) sprintf('%.3g', v), [lo (lo + hi) / 2 hi], ...
                                                                     'UniformOutput', false));
  title(labels{k}, 'Interpreter', 'none');
  if mod(k - 1, cols) == 0, ylabel('goal error / limit'); end
end
axes('Position', [0 0.965 1 0.03], 'Visible', 'off');
text(0.5, 0.5, sprintf('%d of %d fresh worlds reached the goal (o reached, x not, diamond: nominal)', ...
                       sum(reached(2:end)), n - 1), 'HorizontalAlignment', 'center', 'FontWeight', 'bold');
simplan_finish_figure(f, png, 'robustness.png');
end
