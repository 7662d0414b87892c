function simplan_plot_robustness(csv, png)
%SIMPLAN_PLOT_ROBUSTNESS  Success of a planned motion against each perturbed quantity.
%   SIMPLAN_PLOT_ROBUSTNESS(CSV) reads robustness.csv of simplan robustness (one row per world:
%   world 0 the nominal robot, then the fresh perturbed worlds) and draws one panel per perturbed
%   quantity: the world's value of it across, the root's distance from the goal at the end up
%   (log scale), green circles for worlds that reached the goal, red crosses for the others, the
%   nominal world as a black diamond and the soft goal limit dashed. A quantity whose failures
%   gather at one end of its range is the one the motion is sensitive to.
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
dist = max(num(col('root_distance')), 1e-4);
first = col('carry_start_anchors') + 1;
names = header(first:end);
extra = {'anchor', 'carry_start_anchors'};
q = numel(names) + numel(extra);
cols = ceil(sqrt(q));
r = ceil(q / cols);
f = simplan_new_figure(min(300 * cols, 1800), min(230 * r + 60, 1400), png);
soft = 0.1;
for k = 1:q
  subplot(r, cols, k);
  if k <= numel(names)
    x = num(first + k - 1);
    label = names{k};
  else
    c = col(extra{k - numel(names)});
    x = cellfun(@(row) any(strcmp(row{c}, {'drag', '1'})), rows);
    label = [extra{k - numel(names)} ' (0/1)'];
  end
  semilogy(x(~reached), dist(~reached), 'x', 'Color', [0.85 0.2 0.2], 'MarkerSize', 6); hold on;
  semilogy(x(reached), dist(reached), 'o', 'Color', [0.2 0.65 0.3], 'MarkerSize', 5);
  semilogy(x(1), dist(1), 'd', 'Color', [0 0 0], 'MarkerSize', 7, 'LineWidth', 2);
  lo = min(x); hi = max(x);
  if hi <= lo, lo = lo - 0.5; hi = hi + 0.5; end
  semilogy([lo hi], [soft soft], '--', 'Color', [0.5 0.5 0.5]);
  hold off;
  xlim([lo hi]);
  title(label, 'Interpreter', 'none');
  if mod(k - 1, cols) == 0, ylabel('root from goal [m]'); end
end
if exist('sgtitle', 'file') || exist('sgtitle', 'builtin')
  sgtitle(sprintf('%d of %d fresh worlds reached the goal (o reached, x not, diamond nominal)', ...
                  sum(reached(2:end)), n - 1));
end
simplan_finish_figure(f, png, 'robustness.png');
end
