# Sets the time_ms column of a frames.csv to 0 (in place), so that a summary and a report made
# from it depend on the frames only.
import sys
path = sys.argv[1]
lines = open(path).read().split('\n')
header = lines[0].split(',')
col = header.index('time_ms')
out = [lines[0]]
for line in lines[1:]:
    if not line:
        out.append(line)
        continue
    cells = line.split(',')
    if cells[col] != 'nan':
        cells[col] = '0'
    out.append(','.join(cells))
open(path, 'w').write('\n'.join(out))
