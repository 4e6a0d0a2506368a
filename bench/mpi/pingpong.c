/* docs/cluster.md: the MPI round trip of one evaluation's messages, without
 * the evaluation: rank 0 sends OUT bytes to rank 1, which answers with BACK
 * bytes (petune's work and result messages: 456 and 2089 bytes for the
 * paper example, 144 and 88186 for the 256-follower tree).
 *   mpicc -O2 bench/mpi/pingpong.c -o pingpong
 *   mpirun -n 2 ./pingpong 456 2089 */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const int out = argc > 1 ? atoi(argv[1]) : 456, back = argc > 2 ? atoi(argv[2]) : 2089;
  const int reps = 2000;
  char* buf = calloc((size_t)(out > back ? out : back), 1);
  double start = 0;
  for (int i = -100; i < reps; ++i) { /* 100 warm-up round trips */
    if (i == 0) start = MPI_Wtime();
    if (rank == 0) {
      MPI_Send(buf, out, MPI_BYTE, 1, 2, MPI_COMM_WORLD);
      MPI_Recv(buf, back, MPI_BYTE, 1, 3, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    } else if (rank == 1) {
      MPI_Recv(buf, out, MPI_BYTE, 0, 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      MPI_Send(buf, back, MPI_BYTE, 0, 3, MPI_COMM_WORLD);
    }
  }
  if (rank == 0)
    printf("%d bytes out, %d back: %.1f us per round trip\n", out, back,
           (MPI_Wtime() - start) / reps * 1e6);
  free(buf);
  MPI_Finalize();
  return 0;
}
